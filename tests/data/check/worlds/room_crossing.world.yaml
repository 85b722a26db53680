# A room whose corners are listed out of order: two walls cross.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
room:
  corners: [[-1.5, -2.0], [3.5, 2.0], [3.5, -2.0], [-1.5, 2.0]]
  height: 2.5
parts:
  x: { rest: Bottom, at: [1.0, 0.0] }
