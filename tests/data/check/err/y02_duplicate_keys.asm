// duplicate keys in a part file
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : dup_key
}
