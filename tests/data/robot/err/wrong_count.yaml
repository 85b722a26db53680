# an origin with two numbers
urdf: "wrong_count.urdf"
arm: { root: base, tip: l }
