// The anchor of a study (`[[automata]] reference = "replanner"`): the free-space replanner of
// the robot's memory driving the robot directly. The reference point heads straight for
// `map.waypoint` (the goal, or the next waypoint of a shortest way over the cells the sensor
// has seen, unknown cells taken as free) at v0, slowing within d_slow of it, and stops at the
// goal or where the memory says the goal cannot be reached.
automaton replanner

param v0     = 0.05  // speed of the reference point, m/s (the baselines' v0)
param d_slow = 0.1   // the speed falls within this distance of the waypoint, m
param arrive = 0.01  // stop radius, m

require v0 > 0 and d_slow > 0 and arrive > 0, "speeds and distances are positive"

// Positions within 10 km of the origin, as in navigation.ha.
input p:           vec2 from robot.reference in [-1e4, 1e4]
input goal:        vec2 from scenario.goal in [-1e4, 1e4]
input waypoint:    vec2 from map.waypoint in [-1e4, 1e4]
input unreachable: bool from map.unreachable

output velocity: vec2 to robot.reference_velocity = [0, 0]

let e_w = waypoint - p

guard at_goal = norm(goal - p) < arrive

behaviour drive   { velocity = v0 * e_w / max(norm(e_w), d_slow) }
behaviour arrived { }
behaviour walled  { }

initial drive

any   -> arrived when at_goal
drive -> walled  when unreachable
