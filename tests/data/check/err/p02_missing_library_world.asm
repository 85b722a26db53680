// no library and no world statement
assembly radio {

}
