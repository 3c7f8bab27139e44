// The command limited to a speed that vanishes at the goal, u = limit(e, v0 (1 − e^(−|e|))):
// at p = goal both e and the speed are 0, and `limit([0, 0], 0)` is 0/0, at a single point no
// sample lands on. The partiality column of `limit` gives its case (v = [0, 0] and m = 0), and
// Newton steps onto e = 0 (one slot at a time, as for a divisor's zero) find it in `seek`'s
// flow domain (the goal is a parameter: were it an input, the samples of points read only by
// their difference would put p on it without the column). `approach`, which `seek` hands over
// to when something is sensed, leaves for `arrive` before (|e| < 0.01) and is not flagged.
//
// Expected: `undefined-value` at the output of `seek` (witnessed: p = goal); none for
// `approach`, whose flows are proved defined where they run; every search decided.
automaton limit_undefined

param v0   = 0.05
param goal = [1, 2]

input p:      vec2 from robot.reference in [-10, 10]
input sensed: bool from sensor.detected

output velocity: vec2 to robot.reference_velocity

let e = goal - p
let u = limit(e, v0 * (1 - exp(-norm(e))))

behaviour seek     { velocity = u }
behaviour approach { velocity = u }
behaviour arrive   { velocity = [0, 0] }

initial seek

seek     -> approach when sensed
approach -> arrive   when norm(e) < 0.01
