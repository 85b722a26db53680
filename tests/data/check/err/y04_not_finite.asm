// NaN and infinity
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : not_finite
}
