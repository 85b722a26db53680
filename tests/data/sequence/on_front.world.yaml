# The radio's world with the case put down on its front, which is no stable plane of it.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }   # box, top surface at z = 0.75
robot: { at: [0.0, 0.0], yaw: 0deg }
# Walls 1.5 m or more from the table, the robot's start and the cabinet on every side.
room: { corners: [[-1.5, -2.0], [3.5, -2.0], [3.5, 2.5], [-1.5, 2.5]] }
parts:
  case:    { rest: Front, at: [1.00, 0.25],  yaw: 0deg }
  speaker: { rest: Bottom, at: [1.20, -0.20], yaw: 30deg }
  front:   { rest: Back,   at: [1.35, 0.10],  yaw: -45deg }   # holes up
  knob_l:  { rest: Bottom, at: [1.05, -0.25], yaw: 0deg }
  knob_r:  { rest: Bottom, at: [1.50, -0.10], yaw: 90deg }
obstacles:
  - { shape: { box: [0.3, 0.3, 1.0] }, at: [1.6, 0.8, 0.5] }  # a cabinet beside the table
