// A reset that climbs past a bound: every round of a -> b -> a adds 1 to n, declared in [0, 5],
// and no guard keeps it below. Assuming the range, `a -> c when n > 5` could never hold; the
// run takes it: a round takes 2 s (x from 0 to 1 and back at rate 1), n = 6 after the sixth
// `a -> b` at t = 11 s, and `a -> c` fires when `a` is next tried, at t = 12 s (`hexa run`
// ends in `c`).
//
// Expected: `range-broken` at the reset of n (witnessed); no `dead-edge`, no
// `unreachable-behaviour` (the guard n > 5 holds past the broken bound); `overlapping-edges`
// of `a -> b` and `a -> c` witnessed there (x = 1 with n > 5, a point the run does not pass:
// it takes `a -> c` as soon as it enters `a` with n = 6).
automaton range_climb

var x: real = 0 in [0, 1]
var n: real = 0 in [0, 5]

behaviour a { der x = 1 }
behaviour b { der x = -1 }
behaviour c { der x = 0 }

initial a

a -> b when x >= 1 do n := n + 1
b -> a when x <= 0
a -> c when n > 5
