# an object whose mesh is a flat card: it has no convex decomposition
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
parts:
  x: { rest: Bottom, at: [1.0, 0.0] }
objects:
  card: { shape: { mesh: "flat.obj" }, at: [1.3, 0.1], mass: 10g }
