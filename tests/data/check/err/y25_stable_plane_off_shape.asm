// a part whose stable plane lies off its shape
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : plane_off
}
