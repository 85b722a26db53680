# A room of two corners, and walls of no height.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
room: { corners: [[-1.5, -2.0], [3.5, 2.0]], height: 0 }
parts:
  x: { rest: Bottom, at: [1.0, 0.0] }
