table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
parts:
  card: { rest: Bottom, at: [1.0, 0.0] }
