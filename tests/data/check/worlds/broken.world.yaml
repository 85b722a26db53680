robot: { at: [0.0, 0.0, 1.0], yaw: .nan }
parts:
  x: { rest: Bottom, at: [1.0, 0.0], yaw: 30 deg, color: red }
obstacles:
  - { shape: { sphere: 0.1 }, at: [1, 1, 1] }
