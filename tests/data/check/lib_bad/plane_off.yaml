# a compound part whose Bottom plane lies 5 mm below its shape: it would rest on the lower
# block's face, not on the plane its mates and places are written against
name: plane_off
shape:
  compound:
    - { shape: { box: [0.06, 0.04, 0.02] }, at: [0.0, 0.0, 0.0] }
    - { shape: { box: [0.02, 0.02, 0.02] }, at: [0.0, 0.0, 0.02] }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.015] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.03] }
stable: [Bottom, Top]
