// tests/data/plan/roll_short_sighted.asm: the hand camera never sees the roll on the way in
assembly short_sighted {
    library "../../../parts/radio"
    world   "../../../programs/roll.world.yaml"
    robot   "short_sighted.yaml"
    object roll : cylinder
    P.T roll
}
