# a compound part whose Side plane meets none of its pieces: the pieces stop 2 cm from the
# origin along x, and the plane stands at 3 cm (written for a wider shape)
name: plane_astray
shape:
  compound:
    - { shape: { box: [0.04, 0.04, 0.02] }, at: [0.0, 0.0, 0.0] }
    - { shape: { box: [0.02, 0.02, 0.02] }, at: [0.0, 0.0, 0.02] }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.01] }
  Side:   { normal: [1, 0, 0],  point: [0.03, 0, 0] }
stable: [Bottom]
