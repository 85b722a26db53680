# links and joints defined twice, a zero mesh scale, a package path without a file, a floating joint,
# a huge origin, negative, missing and NaN limits, mimics of itself, of a mimic and of a fixed joint
urdf: "elements.urdf"
arm: { root: base, tip: l8 }
