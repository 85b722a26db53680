// syntax: bytes that are not UTF-8
assembly radio {
    part case : radio_case ÿþ
}
