# A 4 cm paper roll on the radio's table; the robot stands 1.5 m from the table's edge.
table: { size: [1.2, 0.8, 0.75], at: [1.2, 0.0] }
robot: { at: [-0.9, 0.0], yaw: 0deg }
# Walls 1.6 m or more from the table and the robot's start on every side.
room: { corners: [[-2.5, -2.0], [3.5, -2.0], [3.5, 2.0], [-2.5, 2.0]] }
objects:
  roll: { shape: { cylinder: { radius: 0.02, height: 0.12 } }, at: [0.85, 0.1], mass: 0.011 }   # a paper tube, 1 mm wall
