// the only grasp blocks the task planes
assembly odd {
    library "../lib_odd"
    world   "../worlds/blocks.world.yaml"
    part a : topgrip
    part b : topgrip

    P.I b.pin into a.hole -> done keep b.Left, b.Right
}
