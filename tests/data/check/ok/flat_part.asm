// a part type whose mesh has no convex decomposition: the simulator takes its hull (W0008)
assembly card {
    library "../lib_flat"
    world   "../worlds/card.world.yaml"
    part card : card
    P.R card rest Bottom
}
