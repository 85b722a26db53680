# The radio world with a hood over the speaker: a plate 1 cm above it, wider than the part,
# so that no finger fits between. The parts of step 1 stay free.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
parts:
  case:    { rest: Bottom, at: [1.00, 0.25],  yaw: 0deg }
  speaker: { rest: Bottom, at: [1.20, -0.20], yaw: 30deg }
  front:   { rest: Back,   at: [1.35, 0.10],  yaw: -45deg }
  knob_l:  { rest: Bottom, at: [1.05, -0.25], yaw: 0deg }
  knob_r:  { rest: Bottom, at: [1.50, -0.10], yaw: 90deg }
obstacles:
  - { shape: { box: [0.16, 0.16, 0.01] }, at: [1.2, -0.2, 0.795] }   # the hood
