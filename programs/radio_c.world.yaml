# The radio's parts in a third initial placement (thesis fig. 3.24c-like): the case lying on
# its left side near the robot's end of the table, the speaker and the panel at the far end.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }   # box, top surface at z = 0.75
robot: { at: [0.0, 0.0], yaw: 0deg }
room: { corners: [[-1.5, -2.0], [3.5, -2.0], [3.5, 2.5], [-1.5, 2.5]] }
parts:
  case:    { rest: Left,   at: [0.90, -0.15], yaw: 30deg }
  speaker: { rest: Bottom, at: [1.55, 0.20],  yaw: 120deg }
  front:   { rest: Back,   at: [1.25, 0.22],  yaw: 0deg }   # holes up
  knob_l:  { rest: Bottom, at: [1.30, -0.25], yaw: -60deg }
  knob_r:  { rest: Bottom, at: [1.65, -0.15], yaw: 15deg }
obstacles:
  - { shape: { box: [0.3, 0.3, 1.0] }, at: [1.6, 0.8, 0.5] }  # a cabinet beside the table
