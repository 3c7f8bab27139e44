// Must flag `overlapping-edges` for the edges out of `a` (both hold at x = 0.5); the edges out
// of `b` are disjoint and must not be flagged.
automaton overlap

var x: real = 0 in [-5, 5]

behaviour a { der x = 1 }
behaviour b { der x = -1 }
behaviour c { der x = 0 }

initial a

a -> b when x > 0
a -> c when x < 1
b -> a when x < -2
b -> c when x > 2
