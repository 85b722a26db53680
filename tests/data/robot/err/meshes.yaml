# collision geometry that does not load
urdf: "meshes.urdf"
arm: { root: base, tip: l3 }

