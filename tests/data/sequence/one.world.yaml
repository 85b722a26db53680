# One case on a table, for a program that only turns it.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
parts:
  case: { rest: Bottom, at: [1.00, 0.25], yaw: 0deg }
