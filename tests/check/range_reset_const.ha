// A reset to a constant outside the declared range: `a -> b` sets x := 3 while x is declared in
// [0, 1]. Assuming the range, `b -> c when x > 2` could never hold (x ≤ 1 < 2), and it was
// proved dead; the run takes it: x reaches 1 at t = 1 s, `a -> b` sets x = 3, and in `b`
// x > 2 holds at once, so `b -> c` fires at t = 1 s (`hexa run` ends in `c`, out-of-range event
// for x at t = 1 s).
//
// Expected: `range-broken` at the reset (witnessed: x set to 3); no `dead-edge`, no
// `unreachable-behaviour`: the guard of `b -> c` holds past the broken range (x > 2).
automaton range_reset_const

var x: real = 0 in [0, 1]

behaviour a { der x = 1 }
behaviour b { der x = -1 }
behaviour c { der x = 0 }

initial a

a -> b when x >= 1 do x := 3
b -> a when x <= 0
b -> c when x > 2
