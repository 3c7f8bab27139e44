// Must chatter into a corner: three behaviours whose flows all push towards the origin, where
// the switching surfaces x = 0 (`a` | `b`, `a` | `c`) and y = 0 (`b` | `c`) meet.
//
// Expected findings:
// - `chattering` (witnessed), once per pair: `a` ⇄ `b` on x = 0 above the origin (n·f_a = -1,
//   n·f_b = 1), `a` ⇄ `c` on x = 0 below it, `b` ⇄ `c` on y = 0 left of it (n·f_b = -1,
//   n·f_c = 1), each confirmed by a run;
// - `chattering` (witnessed) for the corner: `a`, `b` and `c` meet at x = 0, y = 0, where every
//   flow leaves its behaviour at once; the normal components along (x, y) are
//   f_a = (-1, 0), f_b = (1, -1), f_c = (1, 1), confirmed by a run;
// - no `zeno`: the cycles a -> b -> c -> a and a -> c -> b -> a go round through the corner,
//   each edge one of the chattering pairs', and are reported as the corner's chattering;
// - no `overlapping-edges`: the overlaps of `b -> a` with `b -> c` and of `c -> a` with
//   `c -> b` are allowed (listed by `--explain overlapping-edges`, witnessed).
automaton corner

var x: real = 1 in [-2, 2]
var y: real = 1 in [-2, 2]

behaviour a { der x = -1  der y = 0 }
behaviour b { der x = 1   der y = -1 }
behaviour c { der x = 1   der y = 1 }

initial a

a -> b when x < 0 and y >= 0
a -> c when x < 0 and y < 0
// Where two edges hold at once, leaving for `a` comes first, as intended.
allow overlapping-edges
b -> a when x > 0
b -> c when y < 0
allow overlapping-edges
c -> a when x > 0
c -> b when y > 0
