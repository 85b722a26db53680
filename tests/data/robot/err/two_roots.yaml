# a link that hangs from no joint besides the root
urdf: "two_roots.urdf"
arm: { root: base, tip: l3 }

