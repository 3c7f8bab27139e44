// Bug2 as a new user writes it with the language's helpers (issue "Authoring behaviour sets"):
// the m-line from where the robot starts to the goal by `line_dist`, guarded by `if` where the
// line is not defined (the start on the goal), the command limited by `limit`. The shipped
// baseline is automata/bug2.ha; tests/it/lang.rs checks that this one loads, checks clean and
// arrives on simulation I.
automaton bug2_lang

param v0     = 0.05  // m/s
param d_o    = 0.2   // following distance, m
param hit_at = 0.18  // start following this close, m
param free   = 0.19  // leave when the nearest point is this far, m
param band   = 0.01  // half width of the m-line, m
param closer = 0.05  // leave only this much closer to the goal than the hit point, m
param gain   = 10    // distance regulation, 1/m
param arrive = 0.01  // m

input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.nearest in [-1e4, 1e4]
input sensed:   bool from sensor.detected

output velocity: vec2 to robot.reference_velocity = [0, 0]

var start: vec2 = [0, 0] in [-1e4, 1e4]  // where the m-line begins
var hit_d: real = 0 in [0, 3e4]          // the distance to the goal where following began, m

let rho  = dist(p, obstacle)
let away = if rho > 0 then unit(p - obstacle) else [0, 0]
// Counter-clockwise round the obstacle, pulled back to d_o.
let u_follow = limit(rotate(away, pi / 2) + gain * (d_o - rho) * away, 1) * v0
let on_line  = if dist(start, goal) > band then line_dist(p, start, goal) <= band else true

guard at_goal = dist(p, goal) < arrive
guard hit     = sensed and rho < hit_at
guard leave   = on_line and dist(p, goal) < hit_d - closer and dot(goal - p, away) > 0 and rho > free

behaviour goal_attraction { velocity = limit(goal - p, v0) }
behaviour follow          { velocity = u_follow }
behaviour arrived         { }

initial goal_attraction do start := p

any             -> arrived         when at_goal
goal_attraction -> follow          when hit do hit_d := dist(p, goal)
follow          -> goal_attraction when leave
