// tests/data/plan/roll_hidden.asm: a board on the table hides the roll from the head camera
assembly hidden {
    library "../../../parts/radio"
    world   "roll_hidden.world.yaml"
    object roll : cylinder
    P.T roll
}
