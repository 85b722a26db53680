# A block read from a binary STL file, with a hole on top.
name: base
shape: { mesh: "base.stl" }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -15mm] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 15mm] }
stable: [Bottom]
features:
  hole: { point: [0, 0, 15mm], normal: [0, 0, 1] }
grasps: { generate: { step: 45deg } }
