// The overlaps are intended: where both edges out of `a` hold (0 < x < 1), `a -> b` is meant
// to fire first, and the author says so with `allow overlapping-edges`. The edges out of `b`
// overlap too (where x < -2), stated on the later edge this time.
//
// Expected: no `overlapping-edges` finding; two `overlapping-edges` searches, witnessed, each
// with its witness (`a -> b` over `a -> c` in `a`, `b -> a` over `b -> c` in `b`), listed by
// `--explain overlapping-edges FILE`.
automaton overlap_allowed

var x: real = 0 in [-5, 5]

behaviour a { der x = 1 }
behaviour b { der x = -1 }
behaviour c { der x = 0 }

initial a

allow overlapping-edges
a -> b when x > 0
a -> c when x < 1
b -> a when x < -2
allow overlapping-edges
b -> c when x < -1
