name: not_finite
shape: { cylinder: { radius: .nan, height: 1e999 } }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, .inf] }
stable: [Bottom]
