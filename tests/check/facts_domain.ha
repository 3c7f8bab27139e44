// Two inputs whose difference divides: e = goal − p is 0 on a plane of four dimensions
// (p = goal), which no bisection within the budget covers with boxes small enough to leave
// it out. The checker knows what the comparisons a state passed say: in `seek`'s flow domain
// `near` is false, so norm(e) ≥ 0.01 there, and the flows, which divide by the same norm(e),
// are defined. The guard of `seek -> side` divides by norm(e) only after `norm(e) > 1` held
// (the comparisons are tried in order and the machine stops at the first false one), so it is
// defined too.
//
// Expected: no `undefined-value` (proved for the flows and the guards of `seek`: no search
// left open for that code).
automaton facts_domain

param v0 = 0.05

input p:    vec2 from robot.reference in [-10, 10]
input goal: vec2 from scenario.goal in [-10, 10]

output velocity: vec2 to robot.reference_velocity

let e = goal - p
let u = v0 * (1 - exp(-norm(e)^2)) / norm(e) * e

behaviour seek   { velocity = u }
behaviour side   { velocity = [0, 0] }
behaviour arrive { velocity = [0, 0] }

initial seek

seek -> arrive when norm(e) < 0.01
seek -> side   when norm(e) > 1 and dot(e / norm(e), [1, 0]) > 0.99
