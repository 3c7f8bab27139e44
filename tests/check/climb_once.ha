// A cycle that can go round once at most: `slow` climbs to x = 1 and hands over to `fast`,
// which climbs on and could go back only below x = 1, where it never goes again (x' = 0.5 > 0
// after x > 1). From x = 0 the run switches once, at t = 1 s, and x = 1 + 0.5 (t - 1) after:
// x = 30.5 at 60 s, inside the range. No round has a positive length that a timer, a
// hysteresis gap or a clock gives (the guard back is on the same surface x = 1), but the
// second round never starts.
//
// Expected: no `zeno` (proved: a `once-at-most` certificate, right after `slow -> fast` the
// guard of `fast -> slow` needs x < 1, and `fast` moves x only up); no `chattering` (proved:
// both flows move x up); no `instantaneous-cycle` (proved).
automaton climb_once

var x: real = 0 in [-100, 100]

behaviour slow { der x = 1 }
behaviour fast { der x = 0.5 }

initial slow

slow -> fast when x > 1
fast -> slow when x < 1
