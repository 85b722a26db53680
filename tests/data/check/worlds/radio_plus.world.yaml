# The radio world with a duck and a roll of tape for P.U and P.T.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
parts:
  case:    { rest: Bottom, at: [1.00, 0.25],  yaw: 0deg }
  speaker: { rest: Top,    at: [1.20, -0.20], yaw: 30deg }
  front:   { rest: Back,   at: [1.35, 0.10],  yaw: -45deg }
  knob_l:  { rest: Bottom, at: [1.05, -0.25], yaw: 0deg }
  knob_r:  { rest: Top,    at: [1.50, -0.10], yaw: 90deg }
objects:
  duck: { shape: { mesh: "duck.obj" }, at: [1.1, 0.0], yaw: 0deg }
  roll: { shape: { cylinder: { radius: 0.02, height: 0.12 } }, at: [1.1, 0.1] }
