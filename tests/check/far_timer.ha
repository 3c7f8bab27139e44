// A timer past the horizon: `t` is sampled up to the checker's horizon (60 s), but a run has
// every time from 0, and `a -> b` fires at t = 500 s. The guard holds beyond the sample box
// only: a witness there shows the edge live.
//
// Expected: no `dead-edge`, no `unreachable-behaviour`; every search decided.
automaton far_timer

var x: real = 0

behaviour a { der x = 1 }
behaviour b { der x = 0 }

initial a

a -> b when t > 500
