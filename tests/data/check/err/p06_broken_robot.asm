// a robot description whose URDF has broken joints: checked with the program
assembly one {
    library "../../../../parts/radio"
    world   "../worlds/one.world.yaml"
    robot   "../../robot/err/limits.yaml"
    part x : radio_case
    P.R x rest Back
}
