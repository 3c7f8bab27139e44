// A clock reset on the way into a cycle that a guard two edges on needs to grow: `idle -> arm`
// sets c := 0, `arm` is left at once (`arm -> wait` always holds, and leaves c alone), and
// `wait -> idle` needs c >= 2. No two consecutive guards exclude each other; the stretch
// `idle -> arm`, `arm -> wait`, `wait -> idle` does: right after it c = 0 < 2.
// A run from the initial state: y climbs from 0 to 1 in `idle` (1 s), c runs 2 s in `wait`
// while y falls by 2 to -1, then y climbs 2 in 2 s: a round of 4 s, switches at t = 1, 1, 3,
// 5, 5, 7, … s.
//
// Expected: no `instantaneous-cycle` (proved by the stretch of three edges); no `zeno` (a
// clock certificate: c reset to 0, the guard false until it has moved 2 at rate 1, 2 s).
automaton stretch_clock

var c: real = 0
var y: real = 0

behaviour idle { der c = 1  der y = 1 }
behaviour arm  { der c = 1  der y = -1 }
behaviour wait { der c = 1  der y = -1 }

initial idle

idle -> arm  when y > 1 do c := 0
arm  -> wait when true
wait -> idle when c >= 2
