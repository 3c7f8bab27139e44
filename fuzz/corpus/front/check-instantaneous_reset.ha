// Must not flag `instantaneous-cycle`: the reset of `a -> b` makes the guard of `b -> a` false.
automaton instantaneous_reset

var x: real = -1 in [-5, 5]

behaviour a { der x = 1 }
behaviour b { der x = 1 }

initial a

a -> b when x >= 0 do x := -1
b -> a when x >= 0
