// The speaker lies upside down: its mating face points up, so only side grasps keep it free,
// and a 3 cm part on a table cannot be taken from the side by the built-in gripper.
assembly upside_down {
    library "../../../parts/radio"
    world   "upside_down.world.yaml"

    part case    : radio_case
    part speaker : speaker

    P.R case rest Back
    P.I speaker.base into case.speaker_slot -> body
}
