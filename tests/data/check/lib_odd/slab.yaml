# A slab with no grasps.
name: slab
shape: { box: [0.1, 0.1, 0.02] }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.01] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.01] }
stable: [Bottom, Top]
features:
  pin: { point: [0, 0, -0.01], normal: [0, 0, -1] }
