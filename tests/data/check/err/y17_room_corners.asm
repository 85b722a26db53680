// a room with too few corners and no height
assembly bad {
    library "../lib_bad"
    world   "../worlds/room_corners.world.yaml"
    part x : good
}
