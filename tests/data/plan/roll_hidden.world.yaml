table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [-0.9, 0.0], yaw: 0deg }
objects:
  roll: { shape: { cylinder: { radius: 0.02, height: 0.12 } }, at: [0.95, 0.0] }
obstacles:
  - { shape: { box: [0.02, 0.4, 0.6] }, at: [0.8, 0.0, 1.05] }
