// no stable plane turns the wedge slot upward
assembly odd {
    library "../lib_odd"
    world   "../worlds/wedge.world.yaml"
    part w : wedge
    part a : topgrip

    P.I a.pin into w.slot -> done
}
