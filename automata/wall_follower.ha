// A baseline: a wall follower that sees one point. Head for the goal; on meeting an obstacle,
// follow its boundary in one fixed direction (bug0.ha's law), and leave as soon as the goal lies
// on the free side of the nearest point (the goal direction points away from it), the test the
// one-point sensor (`sensor.nearest`) allows. Unlike bug0.ha it does not look along the way
// to the goal, so it leaves toward walls it cannot see the end of; unlike navigation.ha it
// follows in one direction and does not ask for progress.
automaton wall_follower

param v0          = 0.05  // speed of the reference point, m/s
param d_slow      = 0.1   // goal attraction slows within this distance of the goal, m
param d_o         = 0.2   // following distance, m
param delta_hit   = 0.02  // start following at d_o − delta_hit, m
param delta_leave = 0.01  // leave only beyond d_o − delta_leave, m
param gain        = 10    // distance regulation, 1/m
param turn        = 1     // 1: counter-clockwise round obstacles, −1: clockwise
param free_cos    = 0.1   // leave when the goal direction makes at most acos(free_cos) with n
param arrive      = 0.01  // stop radius, m

require v0 > 0 and d_slow > 0 and gain >= 0, "speeds, distances and gains are positive"
require 0 < delta_leave and delta_leave < delta_hit and delta_hit < d_o, "0 < delta_leave < delta_hit < d_o"
require 0 < free_cos and free_cos < 1, "free_cos in (0, 1)"
require turn == 1 or turn == -1, "turn is 1 (counter-clockwise) or -1 (clockwise)"

// Positions (and the repulsion sum) within 10 km of the origin, as in navigation.ha: the
// checker's proofs cover that range, where without one they rest on sampled defaults.
input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.nearest in [-1e4, 1e4]
input sensed:   bool from sensor.detected

output velocity: vec2 to robot.reference_velocity = [0, 0]

let e_ga     = goal - p
let u_ga     = v0 * e_ga / max(norm(e_ga), d_slow)
let rho      = norm(p - obstacle)
let n        = (p - obstacle) / max(rho, 0.001)
let g        = gain * (d_o - rho)
let u_follow = v0 * (rotate(n, turn * pi / 2) + g * n) / sqrt(1 + g^2)

guard at_goal = norm(e_ga) < arrive
guard hit     = sensed and rho < d_o - delta_hit
// Not while closer than d_o − delta_leave: following pulls the robot out first, a hysteresis band
// between hit and leave.
guard goal_free = dot(e_ga, n) > free_cos * norm(e_ga) and rho > d_o - delta_leave

behaviour goal_attraction { velocity = u_ga }
behaviour follow          { velocity = u_follow }
behaviour arrived         { }

initial goal_attraction

any             -> arrived         when at_goal
goal_attraction -> follow          when hit
follow          -> goal_attraction when goal_free
