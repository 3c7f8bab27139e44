// A clock across a cycle of two behaviours: `tick -> tock` resets c := 0, both behaviours let
// it run at rate 1, and `tock -> tick` needs c >= 1. `tick` may be left at once; the clock
// argument (which the checker tries first) bounds the round: every round passes the reset and
// then the guard, so it takes at least 1 s.
//
// Expected: no `zeno` finding; the cycle tick -> tock -> tick has a non-Zeno certificate
// (proved, a clock: `c` reset to 0 by `tick -> tock`, the guard of `tock -> tick` false until
// c has moved 1, rate at most 1 per second: min_round_s 1). No `instantaneous-cycle`.
automaton clock

var c: real = 0 in [0, 10]
var x: real = 0 in [-5, 5]

behaviour tick { der c = 1  der x = 1 }
behaviour tock { der c = 1  der x = -1 }

initial tick

tick -> tock when x > 0 do c := 0
tock -> tick when c >= 1 and x < 0
