// Undefined only beyond the sample box: sqrt(2500 - x) is NaN for x > 2500, and x has no
// declared range. The guard `sqrt(2500 - x) < 10` holds for x in (2400, 2500], so a run from
// x = 0 (x' = 1) leaves at t = 2400 s, before the trap; over `a`'s domain x > 2500 is a point
// where the guard traps, found by the search widened tenfold at a time.
//
// Expected: `undefined-value` (witnessed, x > 2500); every search decided.
automaton far_undefined

var x: real = 0

behaviour a { der x = 1 }
behaviour b { der x = 0 }

initial a

a -> b when sqrt(2500 - x) < 10
