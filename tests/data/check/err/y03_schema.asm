// unknown, missing and mistyped keys
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : schema
}
