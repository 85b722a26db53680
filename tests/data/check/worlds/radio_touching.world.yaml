# The radio world with parts laid close: the speaker's side against the front panel's, and the
# knobs interpenetrating by half a millimetre (within the 1 mm tolerance), diagonally.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
parts:
  case:    { rest: Bottom, at: [1.00, 0.25],  yaw: 0deg }
  speaker: { rest: Bottom, at: [1.20, -0.20], yaw: 0deg }
  front:   { rest: Back,   at: [1.27, -0.20], yaw: 0deg }
  knob_l:  { rest: Bottom, at: [1.05, -0.25], yaw: 0deg }
  knob_r:  { rest: Bottom, at: [1.0666, -0.2334], yaw: 90deg }
