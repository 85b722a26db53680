// tests/data/run/off_slot.asm: a case whose speaker slot is written 3.2 mm off its opening.
// The speaker goes in where the opening's walls put it; released, it is 2 mm or more from
// the mate, so it does not seat and `run` says so (exit 2), though every step succeeded.
assembly radio {
    library "off_slot"
    world   "../../../programs/radio.world.yaml"

    part case    : radio_case
    part speaker : speaker

    P.R case rest Back
    P.I speaker.base into case.speaker_slot -> body
}
