// Goal attraction and obstacle avoidance with hard switches only: the paper's Fig. 8, before the
// fat guard and the boundary-following behaviours of Fig. 10 are added. Same parameters, ports and
// definitions as navigation.ha (Table 2, simulation I). With the goal behind an obstacle, the two
// behaviours switch back and forth on the safety circle |e_oa| = d_o: it chatters.
automaton hard_switch

param v0     = 0.05  // critical velocity, m/s
param zeta   = 10000
param c      = 0.5
param eps    = 10
param d_o    = 0.2   // safety distance, m
param arrive = 0.01  // stop radius, m

require c / eps <= v0, "obstacle avoidance must not outrun the critical velocity"

// Positions are within 10 km of the origin, as in navigation.ha.
input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.obstacle in [-1e4, 1e4]
input sensed:   bool from sensor.detected

output velocity: vec2 to robot.reference_velocity

let e_ga = goal - p
let e_oa = obstacle - p
let u_ga = v0 * (1 - exp(-zeta * norm(e_ga)^2)) / norm(e_ga) * e_ga
let u_oa = -(c / (norm(e_oa)^2 + eps)) / norm(e_oa) * e_oa

guard at_goal = norm(e_ga) < arrive

behaviour goal_attraction { velocity = u_ga }
// u_oa is 0/0 at p = obstacle, in this behaviour's flow domain; as in navigation.ha, the
// invariant excludes the point with a wide margin (a run keeps to about d_o from it).
behaviour avoid_obstacle { velocity = u_oa  invariant norm(e_oa) >= d_o / 4 }
behaviour arrived        { velocity = [0, 0] }

initial goal_attraction

any             -> arrived         when at_goal
goal_attraction -> avoid_obstacle  when sensed and norm(e_oa) < d_o
avoid_obstacle  -> goal_attraction when norm(e_oa) >= d_o
