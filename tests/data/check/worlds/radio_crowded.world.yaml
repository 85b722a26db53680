# The radio world with objects and obstacles in the parts' way: a shelf post through the
# front panel, the duck on `knob_l`, the roll in the case and in a second post.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
parts:
  case:    { rest: Bottom, at: [1.00, 0.25],  yaw: 0deg }
  speaker: { rest: Bottom, at: [1.20, -0.20], yaw: 30deg }
  front:   { rest: Back,   at: [1.35, 0.10],  yaw: -45deg }
  knob_l:  { rest: Bottom, at: [1.05, -0.25], yaw: 0deg }
  knob_r:  { rest: Bottom, at: [1.50, -0.10], yaw: 90deg }
objects:
  duck: { shape: { mesh: "duck.obj" }, at: [1.04, -0.26], yaw: 0deg }
  roll: { shape: { cylinder: { radius: 0.02, height: 0.12 } }, at: [1.00, 0.21] }
obstacles:
  - { shape: { box: [0.3, 0.3, 1.0] }, at: [1.6, 0.8, 0.5] }
  - { shape: { box: [0.1, 0.1, 0.2] }, at: [1.35, 0.10, 0.85] }
  - { shape: { box: [0.02, 0.02, 0.4] }, at: [1.00, 0.19, 0.95] }
