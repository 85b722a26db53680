// a room whose walls cross
assembly bad {
    library "../lib_bad"
    world   "../worlds/room_crossing.world.yaml"
    part x : good
}
