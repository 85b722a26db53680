// an object whose friction coefficient is negative
assembly bad {
    library "../lib_bad"
    world   "../worlds/object_friction.world.yaml"
    part x : good
    object o : unknown
    P.U o
}
