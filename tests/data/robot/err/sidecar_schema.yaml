# a sidecar with wrong types and units
urdf: "chain.urdf"
base: { type: diff, limits: { v: fast } }
arm: { root: base, tip: l3, acceleration: -2 }
gripper: { joints: [j3], max_width: 10in }
