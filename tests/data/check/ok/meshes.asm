// parts made of STL and OBJ meshes, with generated grasps
assembly pegs {
    library "../lib_mesh"
    world   "../worlds/pegs.world.yaml"
    part base : base
    part peg  : peg
    P.I peg.tip into base.hole -> done
}
