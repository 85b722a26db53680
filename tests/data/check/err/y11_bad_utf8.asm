// a part file that is not UTF-8
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : bad_utf8
}
