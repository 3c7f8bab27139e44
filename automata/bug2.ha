// A baseline: Bug2 (Lumelsky and Stepanov, 1987). The m-line is the segment from the start to the
// goal. Head for the goal along it; on meeting an obstacle, remember the distance to the goal
// there (the hit point) and follow the boundary in one fixed direction; leave where the
// m-line is met again closer to the goal than the hit point where the robot can move toward the
// goal (the goal lies on the free side of the nearest point: the local test of the original,
// which sees the obstacle it follows), and head for the goal again. Boundary following is
// bug0.ha's (its comments give the law and the thresholds). Its known failure with a fixed
// direction: long walks round an obstacle that the m-line crosses far away.
automaton bug2

param v0          = 0.05  // speed of the reference point, m/s
param d_slow      = 0.1   // goal attraction slows within this distance of the goal, m
param d_o         = 0.2   // following distance, m
param delta_hit   = 0.02  // start following at d_o − delta_hit, m
param delta_leave = 0.01  // leave only beyond d_o − delta_leave, m
param gain        = 10    // distance regulation, 1/m
param turn        = 1     // 1: counter-clockwise round obstacles, −1: clockwise
param band        = 0.01  // half width of the m-line, m (a fat guard)
param closer      = 0.05  // leave only this much closer to the goal than the hit point, m
param arrive      = 0.01  // stop radius, m

require v0 > 0 and d_slow > 0 and gain >= 0 and band > 0 and closer > 0, "speeds, distances and gains are positive"
require 0 < delta_leave and delta_leave < delta_hit and delta_hit < d_o, "0 < delta_leave < delta_hit < d_o"
require turn == 1 or turn == -1, "turn is 1 (counter-clockwise) or -1 (clockwise)"

// Positions (and the repulsion sum) within 10 km of the origin, as in navigation.ha: the
// checker's proofs cover that range, where without one they rest on sampled defaults.
input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.nearest in [-1e4, 1e4]
input sensed:   bool from sensor.detected

output velocity: vec2 to robot.reference_velocity = [0, 0]

var start: vec2 = [0, 0] in [-1e4, 1e4]  // where the m-line begins: the reference point at t = 0
var hit_d: real = 0 in [0, 3e4]          // the distance to the goal where following began, m

let e_ga = goal - p
let u_ga = v0 * e_ga / max(norm(e_ga), d_slow)
let rho  = norm(p - obstacle)
let n    = (p - obstacle) / max(rho, 0.001)
let g    = gain * (d_o - rho)
// bug0.ha's law, (rotate(n, turn * pi / 2) + g * n) / sqrt(1 + g^2), written as the rotation it
// is (the same in exact arithmetic): n turned from the tangent toward the free side by
// atan(g). The checker's enclosures then bound the speed by v0 without cancelling g against
// sqrt(1 + g^2); with bug0's form they left the band of `on_m_line` not proved unjumpable.
let u_follow = v0 * rotate(n, turn * (pi / 2 - atan2(g, 1)))
// The signed distance of p from the line through start and goal, m: the cross product with the
// line's unit direction (the checker bounds the components of `v / max(norm(v), c)` by 1, and so
// the rate of m_offset by the speed; divided after the cross product, it could not).
let m_dir    = (goal - start) / max(norm(goal - start), 0.001)
let m_offset = cross(m_dir, p - start)

guard at_goal   = norm(e_ga) < arrive
guard hit       = sensed and rho < d_o - delta_hit
guard on_m_line = m_offset == 0 within band
// Toward the goal is away from the nearest point, beyond the hysteresis band between hit and leave.
guard can_leave = dot(e_ga, n) > 0 and rho > d_o - delta_leave
guard leave     = on_m_line and norm(e_ga) < hit_d - closer and can_leave

behaviour goal_attraction { velocity = u_ga }
behaviour follow          { velocity = u_follow }
behaviour arrived         { }

initial goal_attraction do start := p

any             -> arrived         when at_goal
goal_attraction -> follow          when hit do hit_d := norm(e_ga)
follow          -> goal_attraction when leave
