// Four behaviours, two of them left at once: `p -> q` sets m := -3, `q -> r` and `r -> s`
// always hold and leave m alone, and `s -> p` needs m >= 0. Only the stretch of four edges
// shows the round takes time: right after it m = -3. In `s` m rises at rate 1 (3 s from -3 to
// 0) while w falls; in `p` w rises to 1. A run from the initial state: `p` 1 s, then `s` 3 s
// (w from 1 to -2), then `p` 3 s (w from -2 to 1): rounds of 6 s after the first.
//
// Expected: no `instantaneous-cycle` (proved by the stretch p -> q -> r -> s); no `zeno`
// (a clock certificate: m reset to -3, the guard of `s -> p` false until it has moved 3 at
// rate 1, 3 s).
automaton stretch_four

var m: real = 0
var w: real = 0

behaviour p { der m = 0  der w = 1 }
behaviour q { der m = 0  der w = 0 }
behaviour r { der m = 0  der w = 0 }
behaviour s { der m = 1  der w = -1 }

initial p

p -> q when w >= 1 do m := -3
q -> r when true
r -> s when true
s -> p when m >= 0
