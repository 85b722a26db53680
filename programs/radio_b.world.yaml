# The radio's parts in a second initial placement (thesis fig. 3.24b-like): the case at the
# other end of the table and turned, the panel and the knobs spread along the near edge.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }   # box, top surface at z = 0.75
robot: { at: [0.0, 0.0], yaw: 0deg }
room: { corners: [[-1.5, -2.0], [3.5, -2.0], [3.5, 2.5], [-1.5, 2.5]] }
parts:
  case:    { rest: Bottom, at: [1.45, -0.20], yaw: 90deg }
  speaker: { rest: Bottom, at: [0.85, 0.20],  yaw: -30deg }
  front:   { rest: Back,   at: [1.10, -0.15], yaw: 60deg }   # holes up
  knob_l:  { rest: Bottom, at: [1.60, 0.15],  yaw: 45deg }
  knob_r:  { rest: Bottom, at: [0.85, -0.25], yaw: 0deg }
obstacles:
  - { shape: { box: [0.3, 0.3, 1.0] }, at: [1.6, 0.8, 0.5] }  # a cabinet beside the table
