// a room whose last corner repeats the first
assembly bad {
    library "../lib_bad"
    world   "../worlds/room_repeated.world.yaml"
    part x : good
}
