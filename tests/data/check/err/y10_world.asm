// a world file with a missing table, wrong shapes and NaN
assembly bad {
    library "../lib_bad"
    world   "../worlds/broken.world.yaml"
    part x : good
}
