# a lower limit above the upper, and a joint that cannot move
urdf: "limits.urdf"
arm: { root: base, tip: l3 }

