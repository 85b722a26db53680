# The radio world on a table 2.4 m deep: knob_l lies in its middle, 1.2 m from every edge,
# beyond the arm's reach from anywhere the base can stand.
table: { size: [2.4, 2.4, 0.75], at: [1.8, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
parts:
  case:    { rest: Bottom, at: [1.00, 0.25],  yaw: 0deg }
  speaker: { rest: Bottom, at: [0.95, -0.20], yaw: 30deg }   # 35 cm from the edge, in reach
  front:   { rest: Back,   at: [1.35, 0.10],  yaw: -45deg }
  knob_l:  { rest: Bottom, at: [1.80, 0.00],  yaw: 0deg }
  knob_r:  { rest: Bottom, at: [1.50, -0.10], yaw: 90deg }
