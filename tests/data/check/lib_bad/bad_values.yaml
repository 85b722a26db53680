name: bad_values
shape: { box: [0.1, -0.1, 0] }
mass: -5g
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.05] }
stable: [Bottom, Botom, Bottom]
grasps:
  - { position: [0, 0, 0], approach: [0, 0, -1], closing: [1, 0, 0], width: 0 }
