// A baseline: Bug0, the "common sense" bug algorithm (Com in McGuire et al.'s comparison of bug
// algorithms): head for the goal; on meeting an obstacle follow its boundary in one fixed
// direction, and leave it as soon as the straight way toward the goal is free as far as the
// sensor sees (`sensor.goal_clearance`, docs/language.md). It keeps no memory, so it can walk
// round the same obstacle for ever (a U between it and the goal).
//
// Boundary following (shared by bug2.ha and wall_follower.ha): with n the unit vector from the
// nearest obstacle point to the reference point and ρ their distance, the velocity is
// v0 (t + g n)/√(1 + g²), t = n turned by a quarter turn (`turn` = 1: counter-clockwise round the
// obstacle, keeping it on the left; −1: clockwise), g = gain (d_o − ρ): it slides along the
// obstacle and pulls ρ back to d_o. The robot starts following at ρ < d_o − delta_hit and
// leaves when the way keeps more than d_o − delta_leave from every point (delta_leave <
// delta_hit: after leaving, ρ ≥ the clearance, so it cannot meet the same obstacle at once).
automaton bug0

param v0          = 0.05  // speed of the reference point, m/s
param d_slow      = 0.1   // goal attraction slows within this distance of the goal, m
param d_o         = 0.2   // following distance, m
param delta_hit   = 0.02  // start following at d_o − delta_hit, m
param delta_leave = 0.01  // leave when the way keeps d_o − delta_leave, m
param gain        = 10    // distance regulation, 1/m
param turn        = 1     // 1: counter-clockwise round obstacles, −1: clockwise
param arrive      = 0.01  // stop radius, m

require v0 > 0 and d_slow > 0 and gain >= 0, "speeds, distances and gains are positive"
require 0 < delta_leave and delta_leave < delta_hit and delta_hit < d_o, "0 < delta_leave < delta_hit < d_o"
require turn == 1 or turn == -1, "turn is 1 (counter-clockwise) or -1 (clockwise)"

// Positions (and the repulsion sum) within 10 km of the origin, as in navigation.ha: the
// checker's proofs cover that range, where without one they rest on sampled defaults.
input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.nearest in [-1e4, 1e4]
input sensed:   bool from sensor.detected
input clear:    real from sensor.goal_clearance

output velocity: vec2 to robot.reference_velocity = [0, 0]

let e_ga     = goal - p
let u_ga     = v0 * e_ga / max(norm(e_ga), d_slow)
let rho      = norm(p - obstacle)
let n        = (p - obstacle) / max(rho, 0.001)
let g        = gain * (d_o - rho)
let u_follow = v0 * (rotate(n, turn * pi / 2) + g * n) / sqrt(1 + g^2)

guard at_goal = norm(e_ga) < arrive
guard hit     = sensed and rho < d_o - delta_hit
// The second half is implied in a run (the clearance is at most ρ); written, the checker, which
// takes every input apart, sees the hysteresis band between hit and leave too.
guard way_free = clear > d_o - delta_leave and rho > d_o - delta_leave

behaviour goal_attraction { velocity = u_ga }
behaviour follow          { velocity = u_follow }
behaviour arrived         { }

initial goal_attraction

any             -> arrived         when at_goal
goal_attraction -> follow          when hit
follow          -> goal_attraction when way_free
