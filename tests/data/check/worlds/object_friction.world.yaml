# an object whose friction coefficient is negative
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
parts:
  x: { rest: Bottom, at: [1.0, 0.0] }
objects:
  o: { shape: { box: [0.05, 0.05, 0.1] }, at: [1.3, 0.0], friction: -0.5 }
