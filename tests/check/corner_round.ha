// The empty corner (empty_corner.ha) round three behaviours: `a` lowers x to 0, `b` lowers y to
// 0, and `c`, which holds still, goes back to `a` where both are at the floor. From x = y = 1
// the run reaches x = 0 at t = 1 s and y = 0 at t = 2 s; from (0, 0) on every guard of the
// round holds in turn (`hexa run` stops with `instantaneous-cycle` at t = 2 s).
//
// Expected: `instantaneous-cycle` (witnessed at x = y = 0, confirmed by a run from there); no
// `chattering` (no pair of behaviours with edges both ways); no `zeno` finding.
automaton corner_round

var x: real = 1 in [0, 2]
var y: real = 1 in [0, 2]

behaviour a { der x = -1  der y = 0 }
behaviour b { der x = 0   der y = -1 }
behaviour c { der x = 0   der y = 0 }

initial a

a -> b when x <= 0
b -> c when y <= 0
c -> a when x <= 0 and y <= 0
