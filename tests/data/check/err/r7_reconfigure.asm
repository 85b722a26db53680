// P.R of a block whose only grasp closes on its new support
assembly odd {
    library "../lib_odd"
    world   "../worlds/blocks.world.yaml"
    part a : topgrip
    part b : topgrip

    P.R a rest Top keep a.Left
    P.I b.pin into a.hole -> done
}
