// an object nobody described, standing off the table
assembly bad {
    library "../lib_bad"
    world   "../worlds/object_off_table.world.yaml"
    part x : good
    object o : unknown
    P.U o
}
