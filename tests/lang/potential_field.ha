// A potential field as a new user writes it with the language's helpers: the attraction and
// the sensor's sum of repulsions, the command limited in length by `limit`. The shipped
// baseline is automata/potential_field.ha; tests/it/lang.rs checks that this one loads, checks
// clean and arrives on simulation I.
automaton potential_lang

param v0     = 0.05    // top speed, m/s
param d_slow = 0.1     // m
param k_rep  = 0.0012  // repulsion gain, m⁴/s
param arrive = 0.01    // m

input p:    vec2 from robot.reference in [-1e4, 1e4]
input goal: vec2 from scenario.goal in [-1e4, 1e4]
input rep:  vec2 from sensor.repulsion in [-1e4, 1e4]

output velocity: vec2 to robot.reference_velocity = [0, 0]

let attract = limit((goal - p) * (v0 / d_slow), v0)

guard at_goal = dist(p, goal) < arrive

behaviour descend { velocity = limit(attract + k_rep * rep, v0) }
behaviour arrived { }

initial descend

descend -> arrived when at_goal
