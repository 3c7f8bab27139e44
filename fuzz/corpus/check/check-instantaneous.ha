// Must flag `instantaneous-cycle`: once x >= 0 both edges hold at every instant.
automaton instantaneous

var x: real = -1 in [-5, 5]

behaviour a { der x = 1 }
behaviour b { der x = 1 }

initial a

a -> b when x >= 0
b -> a when x >= 0
