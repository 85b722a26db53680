# A knob (the thesis's "button regulator"): 2.4 cm across and 2 cm high, a cap on a square
# skirt whose 7 mm bore, opened by a 3 mm lead-in, takes the 6 mm spindle standing in a hole of the
# front panel. Its shaft end (Bottom) is the skirt's rim.
name: knob
shape:
  compound:
    - { shape: { cylinder: { radius: 0.012, height: 0.012 } }, at: [0, 0, 0.004] }   # the cap, 12 mm of the knob's 20
    - { shape: { box: [0.003, 0.016, 0.005] }, at: [0.005, 0, -0.0045] }   # skirt wall, inner: the 7 mm bore
    - { shape: { box: [0.0015, 0.016, 0.008] }, at: [0.00725, 0, -0.006] }   #   outer, down to the Bottom face
    - { shape: { box: [0.004243, 0.016, 0.0014] }, at: [0.005495, 0, -0.008005], rpy: [0, 45deg, 0] }   #   3 mm lead-in
    - { shape: { box: [0.003, 0.016, 0.005] }, at: [-0.005, 0, -0.0045] }   # skirt wall, inner: the 7 mm bore
    - { shape: { box: [0.0015, 0.016, 0.008] }, at: [-0.00725, 0, -0.006] }   #   outer, down to the Bottom face
    - { shape: { box: [0.004243, 0.016, 0.0014] }, at: [-0.005495, 0, -0.008005], rpy: [0, -45deg, 0] }   #   3 mm lead-in
    - { shape: { box: [0.016, 0.003, 0.005] }, at: [0, 0.005, -0.0045] }   # skirt wall, inner
    - { shape: { box: [0.016, 0.0015, 0.008] }, at: [0, 0.00725, -0.006] }   #   outer
    - { shape: { box: [0.016, 0.004243, 0.0014] }, at: [0, 0.005495, -0.008005], rpy: [-45deg, 0, 0] }   #   3 mm lead-in
    - { shape: { box: [0.016, 0.003, 0.005] }, at: [0, -0.005, -0.0045] }   # skirt wall, inner
    - { shape: { box: [0.016, 0.0015, 0.008] }, at: [0, -0.00725, -0.006] }   #   outer
    - { shape: { box: [0.016, 0.004243, 0.0014] }, at: [0, -0.005495, -0.008005], rpy: [45deg, 0, 0] }   #   3 mm lead-in
mass: 5g
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.01] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.01] }
stable: [Bottom, Top]
features:
  shaft: { point: [0, 0, -0.01], normal: [0, 0, -1] }
# Held 4 mm above its centre, so that the fingers (which reach 8 mm past the grasp point, and
# 1 cm to either side of it across their width) stay clear of the panel it goes onto.
grasps:
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [1, 0, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [0.70710678, 0.70710678, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [0, 1, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, 0, -1], closing: [-0.70710678, 0.70710678, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [1, 0, 0], closing: [0, 1, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [-1, 0, 0], closing: [0, 1, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, 1, 0], closing: [1, 0, 0], width: 24mm }
  - { position: [0, 0, 0.004], approach: [0, -1, 0], closing: [1, 0, 0], width: 24mm }
