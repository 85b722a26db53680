name: bad_syntax
shape: { box: [0.1, 0.1, 0.1]
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.05] }
