# A wedge whose slot faces diagonally: no resting plane turns it upward.
name: wedge
shape: { box: [0.1, 0.1, 0.1] }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.05] }
  Back:   { normal: [0, 1, 0],  point: [0, 0.05, 0] }
stable: [Bottom, Back]
features:
  slot: { point: [0, -0.03, 0.03], normal: [0, -0.7071068, 0.7071068] }
  top:  { point: [0, 0, 0.05], normal: [0, 0, 1] }
grasps: { generate: { step: 90deg } }
