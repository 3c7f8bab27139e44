// The round closes only back at its first guard, as the squash ball's does: `a -> b` needs
// v < -1 and sets v := 0, `b -> c` and `c -> a` always hold and leave v alone, so right after
// the three the first guard needs v < -1 again with v = 0: the stretch of the whole round and
// its first edge once more takes time. In `a` v falls at rate 1: 1 s from 0 to -1.
// A run: a round every 1 s (switches at t = 1, 1, 1, 2, 2, 2, … s).
//
// Expected: no `instantaneous-cycle` (proved by the stretch of four edges, back to `a -> b`);
// no `zeno` (a clock certificate: v reset to 0, the guard false until it has moved 1, 1 s).
automaton stretch_back

var v: real = 0

behaviour a { der v = -1 }
behaviour b { der v = 0 }
behaviour c { der v = 0 }

initial a

a -> b when v < -1 do v := 0
b -> c when true
c -> a when true
