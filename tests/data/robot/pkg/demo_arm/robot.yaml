# An arm whose collision meshes are referenced through package://. `demo_arm` is found above
# the URDF's folder; `shared_meshes` needs `--package-path tests/data/robot/packages`.
urdf: "urdf/demo_arm.urdf"
arm: { root: base, tip: tip, acceleration: 2.0 }
cameras:
  wrist: { link: tool, fx: 200, fy: 200, width: 160, height: 120, range: [0.05, 0.8], noise: 0.004 }
