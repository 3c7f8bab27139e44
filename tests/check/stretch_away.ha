// A reset whose variable the guard two edges on needs to move away from: `a -> b` sets z := 5,
// `b -> c` fires at once without touching z, and `c -> a` needs z < 4: right after the
// stretch z = 5, so the round takes time. In `c` z falls at rate 1: 1 s from 5 to 4.
// A run from the initial state: `a` waits for w to reach 1 (1 s), then `c` 1 s while w falls
// back to 0: rounds of 2 s.
//
// Expected: no `instantaneous-cycle` (proved by the stretch of three edges); no `zeno` (a
// clock certificate: z reset to 5, the guard false until it has moved 1 at rate 1, 1 s).
automaton stretch_away

var z: real = 5
var w: real = 0

behaviour a { der z = 0   der w = 1 }
behaviour b { der z = 0   der w = 0 }
behaviour c { der z = -1  der w = -1 }

initial a

a -> b when w >= 1 do z := 5
b -> c when true
c -> a when z < 4
