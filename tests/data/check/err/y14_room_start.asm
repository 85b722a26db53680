// a room that does not enclose the robot's start
assembly bad {
    library "../lib_bad"
    world   "../worlds/room_start.world.yaml"
    part x : good
}
