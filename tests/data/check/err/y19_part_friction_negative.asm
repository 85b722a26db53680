// a part whose friction coefficient is negative
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : friction_negative
}
