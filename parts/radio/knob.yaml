# A knob (the thesis's "button regulator"): a cylinder 2.4 cm across and 2 cm high whose
# shaft end (Bottom) goes into a hole of the front panel.
name: knob
shape: { cylinder: { radius: 12mm, height: 20mm } }
mass: 5g
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.01] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.01] }
stable: [Bottom, Top]
features:
  shaft: { point: [0, 0, -0.01], normal: [0, 0, -1] }
# Held 4 mm above its centre, so that the fingers (which reach 8 mm past the grasp point, and
# 1 cm to either side of it across their width) stay clear of the panel it goes onto.
grasps:
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [1, 0, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [0.70710678, 0.70710678, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [0, 1, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [-0.70710678, 0.70710678, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [1, 0, 0], closing: [0, 1, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [-1, 0, 0], closing: [0, 1, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, 1, 0], closing: [1, 0, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, -1, 0], closing: [1, 0, 0], width: 24mm }
