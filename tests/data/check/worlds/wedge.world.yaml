table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
parts:
  w: { rest: Bottom, at: [1.0, 0.0] }
  a: { rest: Bottom, at: [1.0, 0.2] }
