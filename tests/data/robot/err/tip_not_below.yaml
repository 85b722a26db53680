# the tip is not below the root
urdf: "chain.urdf"
arm: { root: l2, tip: l1 }

