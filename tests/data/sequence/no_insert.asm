// Only a P.R: nothing to assemble.
assembly turn {
    library "../../../parts/radio"
    world   "one.world.yaml"

    part case : radio_case
    P.R case rest Back
}
