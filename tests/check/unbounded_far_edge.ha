// Must not flag `dead-edge` nor `unreachable-behaviour`: x has no declared range and grows
// without bound, so a run takes `a -> b` at t = 1000 s. The guard cannot hold where witnesses of
// x are sampled ([-100, 100]), and it was once reported dead as if that were proved; the
// search widened tenfold at a time finds a point where it holds.
automaton unbounded_far_edge

var x: real = 0

behaviour a { der x = 1 }
behaviour b { der x = 0 }

initial a

a -> b when x > 1000
