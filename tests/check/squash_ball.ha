// Must be Zeno: a ball that falls, squashes on the floor for a time proportional to its impact
// speed, and rises (three behaviours). The intervals between switches alternate (squash k·u,
// rise e·u/g, fall e·u/g for an impact speed u) while every round of the cycle
// squash -> rise -> fall takes e times as long as the one before. From h0 = 1 m at rest the
// first impact comes at t0 = sqrt(2 h0 / g) with u0 = sqrt(2 g h0), and the rounds sum to
//   t* = t0 + u0 (k + 2 e / g) / (1 - e) = 0.451524 + 4.429447 · 0.183099 / 0.2 = 4.506657 s
// for g = 9.81 m/s², e = 0.8, k = 0.02 s per m/s.
// Expected: `zeno` (witnessed, accumulation at t* ≈ 4.5067 s, ratio e = 0.8 per round of three
// switches); no `chattering`, no `instantaneous-cycle` (proved by the stretch of the whole round
// and its first guard once more: `fall -> squash` needs v < 0, and after the round v = e·u >= 0;
// no pair of consecutive guards excludes, since at a subnormal impact speed k·u rounds to 0).
// `range-broken` (witnessed) for h and v, whose flows in `fall` leave their ranges at h = 2 and
// v = -10, and then for u: v's range no assumption, `fall -> squash` at v < -10 sets u := -v
// above 10.
automaton squash_ball

param g = 9.81
param e = 0.8
param k = 0.02

var h: real = 1 in [-1, 2]
var v: real = 0 in [-10, 10]
// The impact speed, m/s.
var u: real = 0 in [0, 10]

behaviour fall {
    der h = v
    der v = -g
    invariant h >= 0
}
behaviour squash {
    der h = 0
    der v = 0
}
behaviour rise {
    der h = v
    der v = -g
}

initial fall

fall -> squash when h <= 0 and v < 0 do u := -v, v := 0
squash -> rise when dwell >= k * u do v := e * u
rise -> fall when v <= 0
