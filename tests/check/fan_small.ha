// The edge findings on a small fan. Out of `a`: the first edge fires wherever the next two hold
// (`shadowed-edge`, each by the first), one can never hold (`dead-edge`), one overlaps the first
// three (`overlapping-edges`) and with them shadows the last. Out of `b`: edges on disjoint
// intervals of `x`, none flagged.
automaton fan_small

var x: real = 0 in [0, 2]
var y: real = 0 in [0, 2]

behaviour a { der x = 1 }
behaviour b { der x = -1 }
behaviour c { der x = 0 }

initial a

a -> b when x >= 1
a -> b when x >= 1.25
a -> b when x >= 1.5
a -> c when x > 3
a -> c when y > 1
a -> c when y > 1.5
b -> a when x < 0.5
b -> c when x >= 0.5 and x < 1
b -> c when x >= 1 and x < 1.5
b -> c when x >= 1.5
