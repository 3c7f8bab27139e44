// Live only far outside the sample box: x has no declared range and grows at rate 1, and
// `a -> b` needs |x| > 1e4, where no sample of [-100, 100] lies. The search
// over the box widened tenfold at a time finds a point beyond it (checked with the exact
// machine); a run takes the edge at t = 1e4 s.
//
// Expected: no `dead-edge`, no `unreachable-behaviour`; every search decided.
automaton far_live_edge

var x: real = 0

behaviour a { der x = 1 }
behaviour b { der x = 0 }

initial a

a -> b when abs(x) > 1e4
