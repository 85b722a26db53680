# The radio world (programs/radio.world.yaml) with `knob_r` put down on top of the speaker.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
parts:
  case:    { rest: Bottom, at: [1.00, 0.25],  yaw: 0deg }
  speaker: { rest: Bottom, at: [1.20, -0.20], yaw: 30deg }
  front:   { rest: Back,   at: [1.35, 0.10],  yaw: -45deg }
  knob_l:  { rest: Bottom, at: [1.05, -0.25], yaw: 0deg }
  knob_r:  { rest: Bottom, at: [1.21, -0.19], yaw: 90deg }
obstacles:
  - { shape: { box: [0.3, 0.3, 1.0] }, at: [1.6, 0.8, 0.5] }
