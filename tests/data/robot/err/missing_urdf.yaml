# a URDF that is not there
urdf: "nowhere.urdf"
arm: { root: base, tip: l3 }
