// A stretch that starts in the middle of the round: `c -> d` sets q := 7, `d -> a` fires at once
// and leaves q alone, and `a -> b` needs q < 6; `b -> c` fires at once too. No pair of
// consecutive guards excludes (after `d -> a` q can be anything as far as that edge says);
// the stretch `c -> d`, `d -> a`, `a -> b` does. In `a` q falls at rate 1: 1 s from 7 to 6.
// A run from q = 7: `a` 1 s, then `b`, `c`, `d` at one instant and back to `a` with q = 7:
// rounds of 1 s (four switches at t = 1, 2, 3, … s).
//
// Expected: no `instantaneous-cycle` (proved by the stretch from `c -> d` to `a -> b`); no
// `zeno` (a clock certificate: q reset to 7, the guard of `a -> b` false until it has moved
// 1 at rate 1, 1 s).
automaton stretch_late

var q: real = 7

behaviour a { der q = -1 }
behaviour b { der q = 0 }
behaviour c { der q = 0 }
behaviour d { der q = 0 }

initial a

a -> b when q < 6
b -> c when true
c -> d when true do q := 7
d -> a when true
