// A baseline: the artificial potential field of Khatib (1986). No switching but arrival: the
// reference point moves along the sum of an attraction toward the goal and the repulsion of every
// obstacle point in range (`sensor.repulsion`, the negative gradient of
// Σ ½ (1/ρ − 1/ρ₀)², docs/language.md), the sum saturated at the top speed v0. Its known
// failure: a local minimum where attraction and repulsion cancel (a wall or a U straight between
// the robot and the goal), where it stops short of the goal until the time limit.
automaton potential_field

param v0     = 0.05    // top speed of the reference point, m/s
param d_slow = 0.1     // the attraction is v0 beyond this distance from the goal, linear within, m
param k_rep  = 0.0012  // repulsion gain, m⁴/s: one point at 0.2 m (k = 41.7 m⁻³) pushes at v0
param arrive = 0.01    // stop radius, m

require v0 > 0 and d_slow > 0 and k_rep >= 0, "speeds, distances and gains are positive"

// Positions (and the repulsion sum) within 10 km of the origin, as in navigation.ha: the
// checker's proofs cover that range, where without one they rest on sampled defaults.
input p:    vec2 from robot.reference in [-1e4, 1e4]
input goal: vec2 from scenario.goal in [-1e4, 1e4]
input rep:  vec2 from sensor.repulsion in [-1e4, 1e4]

output velocity: vec2 to robot.reference_velocity = [0, 0]

let e_ga  = goal - p
let force = v0 * e_ga / max(norm(e_ga), d_slow) + k_rep * rep

guard at_goal = norm(e_ga) < arrive

behaviour descend { velocity = v0 * force / max(norm(force), v0) }
behaviour arrived { }

initial descend

descend -> arrived when at_goal
