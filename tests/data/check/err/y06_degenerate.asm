// zero-length normals and a grasp closing along its approach
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : degenerate
}
