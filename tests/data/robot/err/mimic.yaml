# a joint that mimics one that does not exist
urdf: "mimic.urdf"
arm: { root: base, tip: l3 }

