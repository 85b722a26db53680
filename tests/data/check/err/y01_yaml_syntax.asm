// a part file that is not YAML
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : bad_syntax
}
