# A knob (the thesis's "button regulator"): a cylinder 2.4 cm across and 2 cm high whose
# shaft end (Bottom) goes into a hole of the front panel.
name: knob
shape: { cylinder: { radius: 12mm, height: 20mm } }
mass: 5g
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, -0.01] }
  Top:    { normal: [0, 0, 1],  point: [0, 0, 0.01] }
stable: [Bottom, Top]
features:
  shaft: { point: [0, 0, -0.01], normal: [0, 0, -1] }
grasps: { generate: { step: 30deg } }
