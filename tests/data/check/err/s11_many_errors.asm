// syntax: several mistakes in one file, all reported
assembly radio {
    library ../../../../parts/radio
    world   "../../../../programs/radio.world.yaml"
    robot   defualt
    part case : radio_case
    part : speaker
    P.R case rest
    P.I speaker.base into case.speaker_slot -> 2body
}
