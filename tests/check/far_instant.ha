// An instantaneous cycle only beyond the sample box: `a -> b` and `b -> a` both need
// x > 1000 and neither moves x, so at x > 1000 they fire in turn without end. A run from
// x = 0 (x' = 1 in `a`) reaches x = 1000 at t = 1000 s and stops there as an instantaneous
// cycle; the witness search widened tenfold at a time finds a point with x > 1000.
//
// Expected: `instantaneous-cycle` (an error, witnessed, x > 1000, confirmed by a run).
automaton far_instant

var x: real = 0

behaviour a { der x = 1 }
behaviour b { der x = 1 }

initial a

a -> b when x > 1000
b -> a when x > 1000
