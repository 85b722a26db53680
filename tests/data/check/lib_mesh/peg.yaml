# A peg read from an OBJ file; it goes into the base's hole.
name: peg
shape: { mesh: "peg.obj" }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -2cm] }
  Side:   { normal: [1, 0, 0],  point: [1cm, 0, 0] }
stable: [Bottom, Side]
features:
  tip: { point: [0, 0, -2cm], normal: [0, 0, -1] }
grasps: { generate: { step: 30deg } }
