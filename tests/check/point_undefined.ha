// The shape of the paper's obstacle avoidance, u = −(c/(|e|² + eps))/|e| · e with
// e = obstacle − p: 0/0 at the single point p = obstacle, which no sample lands on. Newton
// steps from samples solve for the zero of the divisor |e| (one slot at a time, so that
// obstacle − p becomes exactly 0) and find it in `push`'s flow domain. `held` excludes the
// point with an invariant (|e| ≥ 0.05) and is not flagged.
//
// Expected: `undefined-value` at the output of `push` (witnessed: p = obstacle; "in the
// behaviour's domain; reachability not established", with a help naming an invariant or a
// guard); none for `held`, whose flows are proved defined (its invariant says norm(e) ≥ 0.05
// where they run). Left undecided within the budget: the instantaneous-cycle, chattering and
// zeno searches of push ⇄ held.
automaton point_undefined

param c = 0.5
param eps = 10

input p:        vec2 from robot.reference in [-10, 10]
input obstacle: vec2 from sensor.obstacle in [-10, 10]

output velocity: vec2 to robot.reference_velocity

let e = obstacle - p
let u = -(c / (norm(e)^2 + eps)) / norm(e) * e

behaviour push { velocity = u }
behaviour held { velocity = u  invariant norm(e) >= 0.05 }

initial push

push -> held when norm(e) > 3
held -> push when norm(e) < 2
