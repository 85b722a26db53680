# A 6 cm card as a mesh with no thickness: a part file may give a mesh, and this one has no
# convex piece with volume, so the simulator's physics takes its hull (W0008).
name: card
shape: { mesh: "flat.obj" }
mass: 10g
planes:
  Bottom: { normal: [0, 0, -1], point: [0.03, 0.03, 0] }
stable: [Bottom]
features:
  face: { point: [0.03, 0.03, 0], normal: [0, 0, 1] }
grasps:
  - { position: [0.03, 0.03, 0], approach: [0, 0, -1], closing: [1, 0, 0], width: 6cm }
