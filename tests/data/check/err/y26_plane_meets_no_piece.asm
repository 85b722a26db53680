// a part whose plane meets none of the pieces of its compound
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : plane_astray
}
