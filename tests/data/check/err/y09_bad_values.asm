// sizes, masses and widths out of range, bad stable lists
assembly bad {
    library "../lib_bad"
    world   "../worlds/one.world.yaml"
    part x : bad_values
}
