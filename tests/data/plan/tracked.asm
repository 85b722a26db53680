// tests/data/plan/tracked.asm: a P.U that runs, then a P.T, which is not built yet
assembly tidy {
    library "../../../parts/radio"
    world   "tracked.world.yaml"
    object duck : unknown
    object roll : cylinder
    P.U duck
    P.T roll
}
