// an object whose mesh has no convex decomposition: the simulator takes its hull (W0008)
assembly card {
    library "../lib_bad"
    world   "../worlds/flat_mesh.world.yaml"
    part x : good
    object card : unknown
    P.U card
}
