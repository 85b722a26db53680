// a room that does not enclose the table
assembly bad {
    library "../lib_bad"
    world   "../worlds/room_table.world.yaml"
    part x : good
}
