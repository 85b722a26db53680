// The radio on a world whose case lies on a plane it cannot rest on: an error of the world,
// not of the order, so `sequence` refuses it.
assembly radio {
    library "../../../parts/radio"
    world   "on_front.world.yaml"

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
