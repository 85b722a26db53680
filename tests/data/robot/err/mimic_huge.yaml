# a mimic multiplier and a collision origin out of all proportion
urdf: "mimic_huge.urdf"
arm: { root: base, tip: l3 }
