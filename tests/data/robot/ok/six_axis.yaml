# A six-joint arm on a fixed mount: no gripper, no cameras.
urdf: "six_axis.urdf"
arm: { root: base_link, tip: ee_link }
