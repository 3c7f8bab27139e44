// Two guards on one expression with complementary comparisons, with a reset of another variable
// between them: `s > 0` on the way in and `s <= 0` on the way back cannot hold at one instant,
// and the reset of `k` does not change s. The band `x == 0.2 within 0.01` and `x < 0.2 - 0.01`
// meet only at the double nearest 0.19, which the first holds at and the second does not:
// interval bounds rounded only where an operation is inexact see that.
//
// Expected: no `instantaneous-cycle` (both cycles proved: a round takes time); no `zeno`; no
// `chattering`, proved for both pairs: `a` ⇄ `c` because at the band's lower edge x = 0.19
// `c -> a` (x < 0.19, its whole guard) would need `c`, which raises x (x' = 1), to turn it
// true. The `zeno` search of a -> b -> a is proved by cases on y, which no edge sets and no
// behaviour moves (`once-at-most-by-cases`): s = x*y - 0.01 moves at -y in both behaviours, so
// for y in [-1, 0] `b` (entered with s > 0) is never left by `b -> a` (s <= 0), and for y in
// [0, 1] `a` (entered with s <= 0) is never left by `a -> b` (s > 0). The run from
// (x, y) = (0.5, 0.1) switches twice: `a -> b` at t = 0, `b -> a` at t = 0.4 s (x·y = 0.01).
automaton facts_across_jump

var x: real = 0.5 in [-1, 1]
var y: real = 0.1 in [-1, 1]
var k: real = 0 in [0, 10]

let s = x * y - 0.01

behaviour a { der x = -1  der y = 0  der k = 0 }
behaviour b { der x = -1  der y = 0  der k = 1 }
behaviour c { der x = 1  der y = 0  der k = 0 }

initial a

a -> b when s > 0 do k := k + 1
a -> c when x == 0.2 within 0.01 and s <= 0
b -> a when s <= 0
c -> a when x < 0.2 - 0.01
