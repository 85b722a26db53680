// world entries that are there but hold a bad value: reported once, at the value, and not
// also as missing; and a robot that starts ten thousand kilometres away
assembly bad {
    library "../lib_bad"
    world   "../worlds/bad_entries.world.yaml"
    part x : good
    object o : unknown
}
