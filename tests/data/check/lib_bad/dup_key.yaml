name: dup_key
shape: { box: [0.1, 0.1, 0.1] }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.05] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.05] }
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.05] }
stable: [Bottom]
stable: [Top]
