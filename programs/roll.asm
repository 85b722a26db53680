// Pick Tracked (thesis chapter 5): a light paper roll whose radius and place the robot knows
// only through its cameras. It starts 1.5 m from the table, estimates the roll with the head
// camera, moves to a pre-grasp, then approaches with the arm alone while the hand camera
// keeps re-estimating the roll (an EKF) and the pinch follows the estimate; lifts 10 cm and
// puts the roll back standing.
assembly roll {
    library "../parts/radio"
    world   "roll.world.yaml"
    object roll : cylinder
    P.T roll lift 10cm
}
