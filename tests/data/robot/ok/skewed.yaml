# Rotated axes, rpy origins, a prismatic lift (part of the arm chain) and a continuous joint.
urdf: "skewed.urdf"
base: { type: omni, limits: { v: 0.3, w: 0.6, a: 0.3 } }
arm: { root: base, tip: tool, acceleration: 1.5 }
