// a part type whose name disagrees with its file
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : wrong_name
}
