// a node inserted into itself
assembly radio {
    library "../../../../parts/radio"
    world   "../../../../programs/radio.world.yaml"
    part case    : radio_case
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    P.I case.top_slot into case.speaker_slot -> body
}
