// Must not chatter, proved: `up` leaves on the left of the x axis, `down` on its right, so no
// point has both guards switching near it (the surfaces lie outside each other's switching
// region). The state goes round: up and left from (1, 0), down across x = -1, right and back
// up across x = 1 (x = 1 - t, y = t - t²/2 in `up`).
//
// Expected: no `chattering`; the search `up` ⇄ `down` proved, with a `no-sliding` certificate
// (`--explain chattering FILE`); no `zeno` and no `instantaneous-cycle` findings: a non-Zeno
// certificate by hysteresis, though a short circuit skips it at entry: `down -> up` needs
// x > 0.5, which right after `up -> down` (x < -0.5) is at least 1 from its surface, and the
// flow of `down` moves x at 1 per second, so every round takes 1 s at least.
automaton no_sliding_apart

var x: real = 1 in [-3, 3]
var y: real = 0 in [-3, 3]

behaviour up   { der x = -1  der y = x }
behaviour down { der x = 1   der y = x }

initial up

up   -> down when y < 0 and x < -0.5
down -> up   when y > 0 and x > 0.5
