// programs/radio_seq3.asm: sequence 3 of thesis fig. 3.26, six steps in the pattern of sequence
// 1 (P.R, P.I, P.R, P.I, P.I, P.I) with other parameters (the figure's parts are not legible):
// one knob into the panel, the panel onto the case, the other knob into the panel there. (Both
// knobs into the mounted panel is not feasible in our geometry: the fingers meet the case.)
assembly radio {
    library "../parts/radio"
    world   "radio.world.yaml"

    part case    : radio_case
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    1. P.R case rest Back
    2. P.I speaker.base  into case.speaker_slot    -> body
    3. P.R body rest Bottom
    4. P.I knob_l.shaft  into front.hole_l         -> front_l
    5. P.I front_l.back  into body.top_slot        -> half
    6. P.I knob_r.shaft  into half.front.hole_r    -> radio
}
