table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [1.0e7, 1.0e7] }
parts:
  x: { rest: Bottom, at: [.nan, 0.0] }
objects:
  o: { shape: { box: [0.05, 0.05, 0.1] }, at: [1.0, thirty] }
