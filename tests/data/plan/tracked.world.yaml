table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
objects:
  duck: { shape: { mesh: "../../../parts/objects/duck.obj" }, at: [1.0, 0.1], yaw: 30deg }
  roll: { shape: { cylinder: { radius: 0.02, height: 0.12 } }, at: [1.1, -0.25] }
