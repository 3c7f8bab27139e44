// The empty corner (empty_corner.ha) at the top of the ranges: `a` raises x to 2, `b` raises y
// to 2. From x = y = 1 the run reaches x = 2 at t = 1 s and y = 2 at t = 2 s, where x >= 2
// still holds: from (2, 2) on the two edges fire in turn without end (`hexa run` stops with
// `instantaneous-cycle` at t = 2 s). The witness is the high corner of the boxes.
//
// Expected: `instantaneous-cycle` (witnessed at x = y = 2, confirmed by a run from there); no
// `chattering`; no `zeno` finding.
automaton full_corner

var x: real = 1 in [0, 2]
var y: real = 1 in [0, 2]

behaviour a { der x = 1  der y = 0 }
behaviour b { der x = 0  der y = 1 }

initial a

a -> b when x >= 2
b -> a when y >= 2
