# a part that would bounce back faster than it came
name: restitution_high
shape: { box: [0.05, 0.05, 0.05] }
restitution: 1.5
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.025] }
stable: [Bottom]
grasps: { generate: { step: 90deg } }
