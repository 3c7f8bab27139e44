// A dwell past the horizon: `a -> b` needs 300 s in `a`, beyond the sample box of `dwell`
// (up to 60 s); a run takes it at t = 300 s. `b -> a` waits 1 s: rounds of 301 s.
//
// Expected: no `dead-edge`, no `unreachable-behaviour`, no `zeno` (a timer certificate);
// every search decided.
automaton far_dwell

var x: real = 0

behaviour a { der x = 1 }
behaviour b { der x = -1 }

initial a

a -> b when dwell >= 300
b -> a when dwell >= 1
