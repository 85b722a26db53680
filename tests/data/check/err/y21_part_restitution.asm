// a part that would bounce back faster than it came
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : restitution_high
}
