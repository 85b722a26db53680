# a joint limit that is not a number: the parse error points at it
urdf: "bad_number.urdf"
arm: { root: base, tip: l3 }
