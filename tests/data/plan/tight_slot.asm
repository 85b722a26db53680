// tests/data/plan/tight_slot.asm: the radio whose speaker sinks all of its 3 cm into the case:
// the fingers that hold it would go into the case with it
assembly radio {
    library "tight_slot"                // folder of part files, relative to this file
    world   "../../../programs/radio.world.yaml"      // initial scene, relative to this file
    robot   default                 // or: robot "../robots/mine/robot.yaml"

    part case    : radio_case       // instance : part type (a file in the library)
    part speaker : speaker
    part front   : front_panel
    part knob_l  : knob
    part knob_r  : knob

    P.R case rest Back                                  // 1. lay the case on its back: the front opening faces up
    P.I speaker.base  into case.speaker_slot   -> body  // 2. insert; the result is a new node `body`
    P.R body rest Bottom                                // 3. upright again: the top slot faces up
    P.I knob_l.shaft  into front.hole_l        -> front_l
    P.I knob_r.shaft  into front_l.hole_r      -> panel
    P.I panel.back    into body.top_slot       -> radio
}
