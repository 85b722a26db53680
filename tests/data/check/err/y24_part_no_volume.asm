// a part whose open mesh encloses no volume, with no mass to stand in for it
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : no_volume
}
