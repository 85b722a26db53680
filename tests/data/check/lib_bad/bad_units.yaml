name: bad_units
shape: { box: [10cm, 5in, 30deg] }
mass: 3 lb
planes:
  Bottom: { normal: [0, 0, -1cm], point: [0, 0, -5mm] }
stable: [Bottom]
grasps: { generate: { step: 5cm } }
