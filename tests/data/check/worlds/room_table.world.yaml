# A room too short for the table: its far edge sticks through the wall.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
room: { corners: [[-1.5, -2.0], [1.5, -2.0], [1.5, 2.0], [-1.5, 2.0]] }
parts:
  x: { rest: Bottom, at: [1.0, 0.0] }
