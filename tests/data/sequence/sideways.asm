// The radio with its speaker inserted while the case stands upright: the slot faces sideways
// (E0006). `sequence` orders the steps anew.
assembly radio {
    library "../../../parts/radio"
    world   "../../../programs/radio.world.yaml"

    part case    : radio_case
    part speaker : speaker   // the red part
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    P.I speaker.base  into case.speaker_slot   -> body
    P.I knob_l.shaft  into front.hole_l        -> front_l
    P.I knob_r.shaft  into front_l.hole_r      -> panel
    P.I panel.back    into body.top_slot       -> radio
}
