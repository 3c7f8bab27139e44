// Must flag `shadowed-edge`: whenever x > 1, the earlier edge (x > 0) fires first; `late` is
// then unreachable. The third edge (x < -1) is neither dead nor shadowed.
automaton shadowed_edge

var x: real = 0 in [-5, 5]

behaviour a    { der x = 1 }
behaviour b    { der x = 0 }
behaviour late { der x = 0 }
behaviour neg  { der x = 0 }

initial a

a -> b    when x > 0
a -> late when x > 1
a -> neg  when x < -1
