// syntax: statements outside an assembly block
library "../../../../parts/radio"
part case : radio_case
