// The shape of the paper's goal attraction, u = k(|e|)/|e| · e with k(n) = v0 (1 − e^(−n²)):
// each component of e/|e| lies in [−1, 1], so each component of u is at most v0 = 0.05 in
// magnitude and |u| at most v0·√2 < 1.5 v0, though k/|e| alone is unbounded near e = 0. The
// edge to `fast` can never fire. At e = 0, u is 0/0, but `arrive` leaves before (|e| < 0.01).
//
// Expected: `shadowed-edge` for `seek -> fast` (proved: outside the disk |e| < 0.01 its guard
// is false) and `unreachable-behaviour` for `fast` (proved); no `undefined-value` (the flows
// of `seek` are proved defined where they run). The `dead-edge` search for `seek -> fast` is
// undecided: at e = 0 its guard is 0/0, so no box around that point shows it false.
automaton unit_shape

param v0 = 0.05
param goal = [1, 2]

var p: vec2 = [-3, 4] in [-5, 5]

let e = goal - p
let u = v0 * (1 - exp(-norm(e)^2)) / norm(e) * e

behaviour seek { der p = u }
behaviour fast { der p = [0, 0] }
behaviour arrive { der p = [0, 0] }

initial seek

seek -> arrive when norm(e) < 0.01
seek -> fast when norm(u) > 1.5 * v0
