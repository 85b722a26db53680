table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
parts:
  case:    { rest: Top,    at: [1.00, 0.25] }
  speaker: { rest: Botom,  at: [1.20, -0.20] }
  front:   { rest: Back,   at: [3.00, 0.10] }
  knob_l:  { rest: Bottom, at: [1.05, -0.25] }
  knob_r:  { rest: Top,    at: [1.50, -0.10] }
  knob_x:  { rest: Top,    at: [1.50, -0.20] }
