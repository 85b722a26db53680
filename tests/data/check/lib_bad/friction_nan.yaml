# a part whose friction coefficient is NaN
name: friction_nan
shape: { box: [0.05, 0.05, 0.05] }
friction: .nan
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.025] }
stable: [Bottom]
grasps: { generate: { step: 90deg } }
