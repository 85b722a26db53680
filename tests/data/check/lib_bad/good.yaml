# The one sound part type of this library.
name: good
shape: { box: [0.05, 0.05, 0.05] }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.025] }
stable: [Bottom]
grasps: { generate: { step: 90deg } }
