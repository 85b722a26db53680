name: degenerate
shape: { box: [0.1, 0.1, 0.1] }
planes:
  Bottom: { normal: [0, 0, 0], point: [0, 0, -0.05] }
  Top:    { normal: [0, 0, 2], point: [0, 0, 0.05] }
stable: [Bottom, Top]
grasps:
  - { position: [0, 0, 0], approach: [0, 0, -1], closing: [0, 0, 1], width: 0.1 }
  - { position: [0, 0, 0], approach: [0, 0, -1], closing: [1, 0, 0.05], width: 0.1 }
