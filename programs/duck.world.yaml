# A duck-like object on the radio's table; its true shape is for the simulator only.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [0.0, 0.0], yaw: 0deg }
# Walls 1.5 m or more from the table and the robot's start on every side.
room: { corners: [[-1.5, -2.0], [3.5, -2.0], [3.5, 2.0], [-1.5, 2.0]] }
objects:
  duck: { shape: { mesh: "../parts/objects/duck.obj" }, at: [1.0, 0.1], yaw: 30deg }
