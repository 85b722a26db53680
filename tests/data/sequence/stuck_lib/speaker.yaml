# A 6 x 6 x 3 cm speaker. Its membrane is the Top face; it goes into the case base first. The
# grasps hold it 11 mm above its centre, so that the fingers clear the rim of the case's opening
# (1.2 cm deep) when it is in.
name: speaker
shape: { box: [0.06, 0.06, 0.03] }
mass: 50g
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.015] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.015] }
stable: [Bottom, Top]
features:
  base: { point: [0, 0, -0.015], normal: [0, 0, -1] }
grasps:
  - { position: [0, 0, 0.011], approach: [1, 0, 0],  closing: [0, 1, 0], width: 6cm }
  - { position: [0, 0, 0.011], approach: [-1, 0, 0], closing: [0, 1, 0], width: 6cm }
  - { position: [0, 0, 0.011], approach: [0, 1, 0],  closing: [1, 0, 0], width: 6cm }
  - { position: [0, 0, 0.011], approach: [0, -1, 0], closing: [1, 0, 0], width: 6cm }
  - { position: [0, 0, 0.011], approach: [0, 0, -1], closing: [1, 0, 0], width: 6cm }
  - { position: [0, 0, 0.011], approach: [0, 0, 1],  closing: [1, 0, 0], width: 6cm }
