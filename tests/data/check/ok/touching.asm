// parts laid side by side that touch, or overlap by less than 1 mm, are not an overlap
assembly radio {
    library "../../../../parts/radio"
    world   "../worlds/radio_touching.world.yaml"
    part case    : radio_case
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    P.R case rest Back
    P.I speaker.base  into case.speaker_slot   -> body
    P.R body rest Bottom
    P.I knob_l.shaft  into front.hole_l        -> front_l
    P.I knob_r.shaft  into front_l.hole_r      -> panel
    P.I panel.back    into body.top_slot       -> radio keep panel.Front
}
