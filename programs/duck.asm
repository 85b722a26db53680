// Pick Unknown (thesis chapter 4): nobody modelled the duck. The robot finds it with the head
// camera, looks at it with the hand camera from several poses, fuses both cameras into a
// p-SDF, synthesizes a pinch, lifts the duck 10 cm and puts it back where it stood.
assembly duck {
    library "../parts/radio"
    world   "duck.world.yaml"
    object duck : unknown
    P.U duck lift 10cm
}
