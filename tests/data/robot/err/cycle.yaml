# a cycle of joints: l2 and l3 hang from each other
urdf: "cycle.urdf"
arm: { root: base, tip: l3 }

