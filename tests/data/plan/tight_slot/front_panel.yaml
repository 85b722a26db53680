# The front panel: an 8 x 6 x 1 cm plate that sits on top of the case. Its Front face (+z)
# carries the two knob holes; its Back face mates with the case's top slot.
name: front_panel
shape: { box: [0.08, 0.06, 0.01] }
mass: 20g
planes:
  Front: { normal: [0, 0, 1],  point: [0, 0, 0.005] }
  Back:  { normal: [0, 0, -1], point: [0, 0, -0.005] }
stable: [Back, Front]
features:
  back:   { point: [0, 0, -0.005],     normal: [0, 0, -1] }
  hole_l: { point: [-0.02, 0, 0.005],  normal: [0, 0, 1] }
  hole_r: { point: [0.02, 0, 0.005],   normal: [0, 0, 1] }
grasps:
  - { position: [0, 0, 0], approach: [1, 0, 0],  closing: [0, 1, 0], width: 6cm }
  - { position: [0, 0, 0], approach: [-1, 0, 0], closing: [0, 1, 0], width: 6cm }
  - { position: [0, 0, 0], approach: [0, 1, 0],  closing: [1, 0, 0], width: 8cm }
  - { position: [0, 0, 0], approach: [0, -1, 0], closing: [1, 0, 0], width: 8cm }
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [0, 1, 0], width: 6cm }   # high: fingertips clear the table
