// P.U and P.T of parts, P.T of an unknown object, P.R of an object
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
    P.I speaker.base  into case.speaker_slot   -> body
    P.R body rest Bottom
    P.I knob_l.shaft  into front.hole_l        -> front_l
    P.I knob_r.shaft  into front_l.hole_r      -> panel
    P.I panel.back    into body.top_slot       -> radio keep panel.Front
    P.U case
    P.T duck
    P.R roll rest Bottom
    P.T roll lift 10in
    P.U duck lift -5cm
    P.U duck lift 30deg
    P.U duck lift 100m
}
