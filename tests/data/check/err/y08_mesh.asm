// meshes that do not load
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : bad_mesh
}
