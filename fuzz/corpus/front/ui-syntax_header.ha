// syntax: a file must begin with `automaton NAME`.
param x = 1
