// A reset that fixes a sign which a guard two edges on needs the other way: `a -> b` sets
// s := -abs(s) - 1 (at most -1) and restarts the clock w, `b -> c` always holds, and
// `c -> a` needs s > 0. Right after the stretch s <= -1: the round takes time. In `c` s rises
// at rate 2; `a` is left when w, which every behaviour runs at rate 1, is 1 again. A run from
// s = 0: `a` 1 s, s := -1, `c` 0.5 s (s from -1 to 0), `a` 0.5 s: rounds of 1 s after the
// first, each s := -abs(s) - 1 from s ≈ 0.
//
// Expected: no `instantaneous-cycle` (proved by the stretch of three edges); no `zeno` (a
// clock certificate: w reset to 0, the guard of `a -> b` false until it has moved 1, 1 s).
automaton stretch_sign

var s: real = 0
var w: real = 0

behaviour a { der s = 0  der w = 1 }
behaviour b { der s = 0  der w = 1 }
behaviour c { der s = 2  der w = 1 }

initial a

a -> b when w >= 1 do s := -abs(s) - 1, w := 0
b -> c when true
c -> a when s > 0
