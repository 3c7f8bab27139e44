// Two guards that hold together only beyond the sample box: `x > 200` and `x > 150 and
// x < 300` meet for x in (200, 300), outside x's sample box [-100, 100]. A run from x = 0
// (x' = 1) takes `a -> c` at t = 150 s, so the overlap is never met in a run; over `a`'s
// domain it is (x = 250).
//
// Expected: `overlapping-edges` (witnessed, 200 < x < 300); no `dead-edge`, no
// `shadowed-edge`; every search decided.
automaton far_overlap

var x: real = 0

behaviour a { der x = 1 }
behaviour b { der x = 0 }
behaviour c { der x = 0 }

initial a

a -> b when x > 200
a -> c when x > 150 and x < 300
