name: schema
shap: { box: [0.1, 0.1, 0.1] }
mass: heavy
planes:
  Bottom: { normal: [0, 0, -1] }
  Top: [0, 0, 1]
stable: Bottom
features:
  "my hole": { point: [0, 0, 0], normal: [0, 0, 1] }
grasps:
  - { position: [0, 0], approach: [0, 0, -1], closing: [1, 0, 0] }
