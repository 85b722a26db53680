// programs/radio_seq1.asm: sequence 1 of thesis fig. 3.26 (P.R, P.I, P.R, P.I, P.I, P.I), the
// order of fig. 3.23 and of radio.asm: the case on its back for the speaker, upright again,
// the knobs into the panel, the panel onto the case.
assembly radio {
    library "../parts/radio"
    world   "radio.world.yaml"

    part case    : radio_case
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    1. P.R case rest Back
    2. P.I speaker.base  into case.speaker_slot  -> body
    3. P.R body rest Bottom
    4. P.I knob_l.shaft  into front.hole_l       -> front_l
    5. P.I knob_r.shaft  into front_l.hole_r     -> panel
    6. P.I panel.back    into body.top_slot      -> radio
}
