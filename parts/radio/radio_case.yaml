# The radio's case: a 9 x 7 x 8 cm shell. Part frame at its centre, x to the right, y to the
# back, z up. The front (-y) has a 6.2 cm square opening 1.2 cm deep for the speaker, shallow
# enough that the fingers holding the 3 cm speaker stay above its rim; the top carries the
# front panel.
name: radio_case
shape:
  compound:
    - { shape: { box: [0.090, 0.058, 0.080] }, at: [0.0, 0.006, 0.0] }        # rear block
    - { shape: { box: [0.014, 0.012, 0.080] }, at: [-0.038, -0.029, 0.0] }    # front left pillar
    - { shape: { box: [0.014, 0.012, 0.080] }, at: [0.038, -0.029, 0.0] }     # front right pillar
    - { shape: { box: [0.062, 0.012, 0.009] }, at: [0.0, -0.029, 0.0355] }    # front top bar
    - { shape: { box: [0.062, 0.012, 0.009] }, at: [0.0, -0.029, -0.0355] }   # front bottom bar
mass: 120g
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.04] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.04] }
  Front:  { normal: [0, -1, 0], point: [0, -0.035, 0] }
  Back:   { normal: [0, 1, 0],  point: [0, 0.035, 0] }
  Left:   { normal: [-1, 0, 0], point: [-0.045, 0, 0] }
  Right:  { normal: [1, 0, 0],  point: [0.045, 0, 0] }
stable: [Bottom, Back, Left, Right]
features:
  speaker_slot: { point: [0, -0.023, 0], normal: [0, -1, 0] }   # floor of the front opening
  top_slot:     { point: [0, 0, 0.04],   normal: [0, 0, 1] }      # where the panel sits
grasps: { generate: { step: 45deg } }
