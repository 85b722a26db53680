# a URDF that is not well-formed XML
urdf: "not_xml.urdf"
arm: { root: base, tip: l3 }

