// A behaviour reachable only through an edge live beyond the sample box: `a -> b` needs
// x > 300 (a run: t = 300 s), `b -> c` a dwell of 1 s. Were `a -> b` taken for dead, `b` and
// `c` would be unreachable.
//
// Expected: no `dead-edge`, no `unreachable-behaviour`; every search decided.
automaton far_chain

var x: real = 0

behaviour a { der x = 1 }
behaviour b { der x = 0 }
behaviour c { der x = 0 }

initial a

a -> b when x > 300
b -> c when dwell >= 1
