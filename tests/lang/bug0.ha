// Bug0 as a new user writes it with the language's helpers: follow an obstacle until the way
// toward the goal is free (`sensor.goal_clearance`), the follow direction by `rotate`, the
// turn toward the goal measured by `angle_between`, the commands limited by `limit`. The
// shipped baseline is automata/bug0.ha; tests/it/lang.rs checks that this one loads, checks
// clean and arrives on simulation I.
automaton bug0_lang

param v0     = 0.05  // m/s
param d_o    = 0.2   // following distance, m
param hit_at = 0.18  // start following this close, m
param free   = 0.19  // leave when the way keeps this far from every point, m
param gain   = 10    // distance regulation, 1/m
param arrive = 0.01  // m

input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.nearest in [-1e4, 1e4]
input sensed:   bool from sensor.detected
input clear:    real from sensor.goal_clearance

output velocity: vec2 to robot.reference_velocity = [0, 0]

let rho      = dist(p, obstacle)
let away     = if rho > 0 then unit(p - obstacle) else [0, 0]
let u_follow = limit(rotate(away, pi / 2) + gain * (d_o - rho) * away, 1) * v0

guard at_goal = dist(p, goal) < arrive
guard hit     = sensed and rho < hit_at
// The way is free, and the goal lies on the free side (less than a right angle off `away`).
guard leave = clear > free and rho > free and abs(angle_between(away, goal - p)) < pi / 2

behaviour goal_attraction { velocity = limit(goal - p, v0) }
behaviour follow          { velocity = u_follow }
behaviour arrived         { }

initial goal_attraction

any             -> arrived         when at_goal
goal_attraction -> follow          when hit
follow          -> goal_attraction when leave
