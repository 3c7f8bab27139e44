// Two resets of one variable on the way round: `a -> b` sets u := 1, `b -> c` adds 1 (u = 2),
// and `c -> a` needs u < 1.5. After `b -> c` alone u can be anything (it adds 1 to what u was),
// so no pair excludes; the stretch of three edges does (u = 2 right after it). The clock w,
// reset by `a -> b` and run at rate 1 everywhere, makes `a` wait 1 s since the last reset; in
// `c` u falls at rate 1 (0.5 s from 2 to 1.5). A run: rounds of 1 s.
//
// Expected: no `instantaneous-cycle` (proved by the stretch of three edges); no `zeno` (a
// clock certificate on w, 1 s).
automaton stretch_two_resets

var u: real = 0
var w: real = 0

behaviour a { der u = 0   der w = 1 }
behaviour b { der u = 0   der w = 1 }
behaviour c { der u = -1  der w = 1 }

initial a

a -> b when w >= 1 do u := 1, w := 0
b -> c when true do u := u + 1
c -> a when u < 1.5
