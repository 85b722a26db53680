// an object that weighs nothing
assembly bad {
    library "../lib_bad"
    world   "../worlds/object_mass.world.yaml"
    part x : good
    object o : unknown
    P.U o
}
