# a part whose friction coefficient is negative
name: friction_negative
shape: { box: [0.05, 0.05, 0.05] }
friction: -0.3
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.025] }
stable: [Bottom]
grasps: { generate: { step: 90deg } }
