# a zero-length joint axis
urdf: "zero_axis.urdf"
arm: { root: base, tip: l3 }

