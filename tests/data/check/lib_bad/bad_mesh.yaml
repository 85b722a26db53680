name: bad_mesh
shape:
  compound:
    - { shape: { mesh: "garbage.stl" } }
    - { shape: { mesh: "missing.obj" }, at: [0, 0, 0.1] }
    - { shape: { mesh: "model.ply" } }
