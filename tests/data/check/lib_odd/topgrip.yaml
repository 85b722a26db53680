# A block that can only be grasped from the top, closing across x.
name: topgrip
shape: { box: [0.05, 0.05, 0.05] }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.025] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.025] }
  Left:   { normal: [-1, 0, 0], point: [-0.025, 0, 0] }
  Right:  { normal: [1, 0, 0],  point: [0.025, 0, 0] }
stable: [Bottom, Top]
features:
  pin:  { point: [0, 0, -0.025], normal: [0, 0, -1] }
  hole: { point: [0, 0, 0.025], normal: [0, 0, 1] }
grasps:
  - { position: [0, 0, 0], approach: [0, 0, -1], closing: [1, 0, 0], width: 5cm }
