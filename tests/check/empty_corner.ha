// Two behaviours that empty one variable each, in turn: `a` lowers x to 0, `b` lowers y to 0,
// and each leaves when its variable reaches the floor of its range. From x = y = 1 the run
// reaches x = 0 at t = 1 s (to `b`) and y = 0 at t = 2 s (back to `a`), where x <= 0 still
// holds: from (0, 0) on both guards hold, and the edges fire in turn without end (`hexa run`
// stops with `instantaneous-cycle` at t = 2 s). Both guards hold together only at that
// corner of the ranges, which the midpoints of the search's boxes never are.
//
// Expected: `instantaneous-cycle` (witnessed at x = y = 0, confirmed by a run from there);
// no `chattering` (proved: each flow moves the other's variable not at all); no `zeno`
// finding, and the cycle's Zeno search answered by the instantaneous cycle.
automaton empty_corner

var x: real = 1 in [0, 2]
var y: real = 1 in [0, 2]

behaviour a { der x = -1  der y = 0 }
behaviour b { der x = 0   der y = -1 }

initial a

a -> b when x <= 0
b -> a when y <= 0
