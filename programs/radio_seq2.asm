// programs/radio_seq2.asm: the five-step sequence 2 of thesis fig. 3.26 (P.I, P.I, P.I, P.R, P.I).
// The panel goes onto the upright case first, then the body is laid on its back so that the
// front opening faces up for the speaker.
assembly radio {
    library "../parts/radio"
    world   "radio.world.yaml"

    part case    : radio_case
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    1. P.I knob_l.shaft  into front.hole_l     -> front_l
    2. P.I knob_r.shaft  into front_l.hole_r   -> panel
    3. P.I panel.back    into case.top_slot    -> body
    4. P.R body rest Back
    5. P.I speaker.base  into body.speaker_slot -> radio
}
