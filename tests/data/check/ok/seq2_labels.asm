// sequence 2 of fig. 3.26 with labels
assembly radio {
    library "../../../../parts/radio"
    world   "../../../../programs/radio.world.yaml"
    part case    : radio_case
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    1. P.I knob_l.shaft into front.hole_l -> front_l
    2. P.I knob_r.shaft into front_l.hole_r -> panel
    3. P.I panel.back into case.top_slot -> body keep panel.Front
    4. P.R body rest Back
    5. P.I speaker.base into body.speaker_slot -> radio
}
