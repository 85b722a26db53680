// legal but suspicious things warn
assembly radio {
    library "../../../../parts/radio"
    world   "../worlds/radio_plus.world.yaml"
    object duck : unknown
    object roll : cylinder
    part case    : radio_case
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    P.R case rest Back
    P.R case rest Back
    P.I speaker.base into case.speaker_slot -> body keep speaker.Top, speaker.Top
    P.R body rest Bottom keep body.Back
    P.I knob_l.shaft  into front.hole_l        -> front_l
    P.I knob_r.shaft  into front_l.hole_r      -> panel
    P.I panel.back into body.top_slot -> radio keep panel.Front, panel.knob_l.Top
    P.U duck lift 15cm
}
