# The front panel: an 8 x 6 x 1 cm plate that sits on top of the case. Its Front face (+z)
# carries the two knob holes, a potentiometer's 6 mm spindle standing 7 mm proud in each; its
# Back face mates with the case's top slot, two 6 mm square holes (with a 3 mm lead-in) taking
# the case's locating pins. With the spindles up it rests on its Back only.
name: front_panel
shape:
  compound:
    - { shape: { box: [0.08, 0.06, 0.005] }, at: [0, 0, 0.0025] }   # the plate above the pin holes (z from 0 to 5 mm)
    - { shape: { cylinder: { radius: 0.003, height: 0.007 } }, at: [0.02, 0, 0.0085] }   # a potentiometer's 6 mm spindle through its hole, 7 mm proud
    - { shape: { cylinder: { radius: 0.003, height: 0.007 } }, at: [-0.02, 0, 0.0085] }   # a potentiometer's 6 mm spindle through its hole, 7 mm proud
    - { shape: { box: [0.048, 0.06, 0.005] }, at: [0, 0, -0.0025] }   # back layer (z from -5 to 0 mm) between the pin holes
    - { shape: { box: [0.004, 0.06, 0.005] }, at: [0.038, 0, -0.0025] }   # back layer, end strip
    - { shape: { box: [0.012, 0.024, 0.005] }, at: [0.03, 0.018, -0.0025] }   # back layer, beside the pin hole
    - { shape: { box: [0.012, 0.024, 0.005] }, at: [0.03, -0.018, -0.0025] }   # back layer, beside the pin hole
    - { shape: { box: [0.003, 0.012, 0.002] }, at: [0.0345, 0, -0.001] }   # pin hole wall: a 6 mm square hole, 5 mm deep
    - { shape: { box: [0.004243, 0.012, 0.0014] }, at: [0.034995, 0, -0.003005], rpy: [0, 45deg, 0] }   #   3 mm lead-in
    - { shape: { box: [0.003, 0.012, 0.002] }, at: [0.0255, 0, -0.001] }   # pin hole wall: a 6 mm square hole, 5 mm deep
    - { shape: { box: [0.004243, 0.012, 0.0014] }, at: [0.025005, 0, -0.003005], rpy: [0, -45deg, 0] }   #   3 mm lead-in
    - { shape: { box: [0.012, 0.003, 0.002] }, at: [0.03, 0.0045, -0.001] }   # pin hole wall
    - { shape: { box: [0.012, 0.004243, 0.0014] }, at: [0.03, 0.004995, -0.003005], rpy: [-45deg, 0, 0] }   #   3 mm lead-in
    - { shape: { box: [0.012, 0.003, 0.002] }, at: [0.03, -0.0045, -0.001] }   # pin hole wall
    - { shape: { box: [0.012, 0.004243, 0.0014] }, at: [0.03, -0.004995, -0.003005], rpy: [45deg, 0, 0] }   #   3 mm lead-in
    - { shape: { box: [0.004, 0.06, 0.005] }, at: [-0.038, 0, -0.0025] }   # back layer, end strip
    - { shape: { box: [0.012, 0.024, 0.005] }, at: [-0.03, 0.018, -0.0025] }   # back layer, beside the pin hole
    - { shape: { box: [0.012, 0.024, 0.005] }, at: [-0.03, -0.018, -0.0025] }   # back layer, beside the pin hole
    - { shape: { box: [0.003, 0.012, 0.002] }, at: [-0.0255, 0, -0.001] }   # pin hole wall: a 6 mm square hole, 5 mm deep
    - { shape: { box: [0.004243, 0.012, 0.0014] }, at: [-0.025005, 0, -0.003005], rpy: [0, 45deg, 0] }   #   3 mm lead-in
    - { shape: { box: [0.003, 0.012, 0.002] }, at: [-0.0345, 0, -0.001] }   # pin hole wall: a 6 mm square hole, 5 mm deep
    - { shape: { box: [0.004243, 0.012, 0.0014] }, at: [-0.034995, 0, -0.003005], rpy: [0, -45deg, 0] }   #   3 mm lead-in
    - { shape: { box: [0.012, 0.003, 0.002] }, at: [-0.03, 0.0045, -0.001] }   # pin hole wall
    - { shape: { box: [0.012, 0.004243, 0.0014] }, at: [-0.03, 0.004995, -0.003005], rpy: [-45deg, 0, 0] }   #   3 mm lead-in
    - { shape: { box: [0.012, 0.003, 0.002] }, at: [-0.03, -0.0045, -0.001] }   # pin hole wall
    - { shape: { box: [0.012, 0.004243, 0.0014] }, at: [-0.03, -0.004995, -0.003005], rpy: [45deg, 0, 0] }   #   3 mm lead-in
mass: 20g
planes:
  Front: { normal: [0, 0, 1],  point: [0, 0, 0.005] }
  Back:  { normal: [0, 0, -1], point: [0, 0, -0.005] }
stable: [Back]
features:
  back:   { point: [0, 0, -0.005],     normal: [0, 0, -1] }
  hole_l: { point: [-0.02, 0, 0.005],  normal: [0, 0, 1] }
  hole_r: { point: [0.02, 0, 0.005],   normal: [0, 0, 1] }
grasps:
  - { position: [0, 0, 0], approach: [1, 0, 0],  closing: [0, 1, 0], width: 6cm }
  - { position: [0, 0, 0], approach: [-1, 0, 0], closing: [0, 1, 0], width: 6cm }
  - { position: [0, 0, 0], approach: [0, 1, 0],  closing: [1, 0, 0], width: 8cm }
  - { position: [0, 0, 0], approach: [0, -1, 0], closing: [1, 0, 0], width: 8cm }
  - { position: [0, 0, 0.0065], approach: [0, 0, -1], closing: [0, 1, 0], width: 6cm }  # high: the fingertips (8 mm past it) stay 3.5 mm above the Back face, clear of the table and the case
