// units that do not exist or do not fit
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : bad_units
}
