# a joint whose parent link does not exist
urdf: "missing_parent.urdf"
arm: { root: base, tip: l3 }

