# The radio's case: a 9 x 7 x 8 cm shell. Part frame at its centre, x to the right, y to the
# back, z up. The front (-y) has a 6.2 cm square opening 1.2 cm deep for the speaker, shallow
# enough that the fingers holding the 3 cm speaker stay above its rim, its mouth opened by a
# 3 mm lead-in all round; the top carries the front panel, located by two pins that go into
# the holes in the panel's back. The simulator's physics collides these very pieces: the
# speaker goes in only where the opening lets it.
name: radio_case
shape:
  compound:
    - { shape: { box: [0.09, 0.058, 0.08] }, at: [0, 0.006, 0] }   # rear block: the opening's floor at y = -0.023
    - { shape: { box: [0.011, 0.012, 0.08] }, at: [0.0395, -0.029, 0] }   # front right pillar
    - { shape: { box: [0.003, 0.009, 0.08] }, at: [0.0325, -0.0275, 0] }   #   its inner edge, behind the lead-in
    - { shape: { box: [0.004243, 0.0014, 0.08] }, at: [0.032995, -0.033005, 0], rpy: [0, 0, -45deg] }   #   its 3 mm lead-in, 45 deg
    - { shape: { box: [0.011, 0.012, 0.08] }, at: [-0.0395, -0.029, 0] }   # front left pillar
    - { shape: { box: [0.003, 0.009, 0.08] }, at: [-0.0325, -0.0275, 0] }   #   its inner edge, behind the lead-in
    - { shape: { box: [0.004243, 0.0014, 0.08] }, at: [-0.032995, -0.033005, 0], rpy: [0, 0, 45deg] }   #   its 3 mm lead-in, 45 deg
    - { shape: { box: [0.062, 0.012, 0.006] }, at: [0, -0.029, 0.037] }   # front top bar
    - { shape: { box: [0.062, 0.009, 0.003] }, at: [0, -0.0275, 0.0325] }   #   its inner edge, behind the lead-in
    - { shape: { box: [0.068, 0.004243, 0.0014] }, at: [0, -0.033005, 0.032995], rpy: [135deg, 0, 0] }   #   its 3 mm lead-in, 45 deg
    - { shape: { box: [0.062, 0.012, 0.006] }, at: [0, -0.029, -0.037] }   # front bottom bar
    - { shape: { box: [0.062, 0.009, 0.003] }, at: [0, -0.0275, -0.0325] }   #   its inner edge, behind the lead-in
    - { shape: { box: [0.068, 0.004243, 0.0014] }, at: [0, -0.033005, -0.032995], rpy: [45deg, 0, 0] }   #   its 3 mm lead-in, 45 deg
    - { shape: { cylinder: { radius: 0.0025, height: 0.0035 } }, at: [0.03, 0, 0.04175] }   # locating pin for the panel, 3.5 mm tall
    - { shape: { cylinder: { radius: 0.0025, height: 0.0035 } }, at: [-0.03, 0, 0.04175] }   # locating pin for the panel, 3.5 mm tall
mass: 120g
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.04] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.04] }
  Front:  { normal: [0, -1, 0], point: [0, -0.035, 0] }
  Back:   { normal: [0, 1, 0],  point: [0, 0.035, 0] }
  Left:   { normal: [-1, 0, 0], point: [-0.045, 0, 0] }
  Right:  { normal: [1, 0, 0],  point: [0.045, 0, 0] }
stable: [Bottom, Left, Right]   # never on its back: the speaker slot never faces up
features:
  speaker_slot: { point: [0, -0.023, 0], normal: [0, -1, 0] }   # floor of the front opening
  top_slot:     { point: [0, 0, 0.04],   normal: [0, 0, 1] }      # where the panel sits
grasps: { generate: { step: 45deg } }
