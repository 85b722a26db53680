// an inner feature that faces sideways
assembly radio {
    library "../../../../parts/radio"
    world   "../../../../programs/radio.world.yaml"
    part case    : radio_case
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    P.R case rest Back
    P.I speaker.base  into case.speaker_slot   -> body
    P.R body rest Bottom
    P.I knob_l.shaft into front.hole_l -> front_l
    P.I front_l.back into body.top_slot -> upper
    P.R upper rest Back
    P.I knob_r.shaft into upper.front.hole_r -> radio
}
