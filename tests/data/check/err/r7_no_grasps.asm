// a part with no grasps
assembly odd {
    library "../lib_odd"
    world   "../worlds/slab.world.yaml"
    part s : slab
    part a : topgrip

    P.I s.pin into a.hole -> done
}
