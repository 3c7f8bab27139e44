// The paper's navigation automaton (automata/navigation.ha) steered by the robot's memory: goal
// attraction heads for `map.waypoint` (the goal where the straight way there is clear over the
// occupancy grid of what the sensor has seen, else the next waypoint of a shortest way to it,
// unknown cells taken as free) instead of the goal itself, and the paper's obstacle avoidance
// and boundary following keep the robot off what the grid does not hold yet. It stops at the
// goal, or where the memory says that what has been seen walls the goal off (`walled`).
// docs/studies.md, "The anchor", compares it with the replanner that drives to the waypoint
// alone.
automaton memory

param v0     = 0.05  // critical velocity, m/s
param zeta   = 10000
param c      = 0.5
param eps    = 10
param lambda = 1
param d_o    = 0.14  // safety distance, m: inside the clearance the memory plans with
param delta  = 0.01  // fat-guard half width, m
param arrive = 0.01  // stop radius, m
param settle = 0.5   // boundary following before it may end, s

require c / eps <= v0, "obstacle avoidance must not outrun the critical velocity"
require settle >= 0, "the settling time is a time, s"

// Positions within 10 km of the origin, as in navigation.ha.
input p:           vec2 from robot.reference in [-1e4, 1e4]
input goal:        vec2 from scenario.goal in [-1e4, 1e4]
input waypoint:    vec2 from map.waypoint in [-1e4, 1e4]
input unreachable: bool from map.unreachable
input obstacle:    vec2 from sensor.obstacle in [-1e4, 1e4]
input sensed:      bool from sensor.detected

output velocity: vec2 to robot.reference_velocity

// The paper's attraction, to the waypoint; the rest as in navigation.ha. The safety distance
// d_o lies inside the clearance the memory plans with (the sensor's `block`, 0.15 m by default,
// to a cell's centre): at or above it, the memory sent the robot into gaps that the obstacle
// avoidance would not let it through, and the two took turns there. Below it, the avoidance
// acts only where the memory has not seen what is there.
let e_ga  = waypoint - p
let e_oa  = obstacle - p
let u_ga  = v0 * (1 - exp(-zeta * norm(e_ga)^2)) / norm(e_ga) * e_ga
let u_oa  = -(c / (norm(e_oa)^2 + eps)) / norm(e_oa) * e_oa
let u_cw  = lambda * rotate(u_oa, -pi / 2)
let u_ccw = lambda * rotate(u_oa, pi / 2)

guard at_goal     = norm(goal - p) < arrive
guard at_waypoint = norm(e_ga) < arrive
guard on_boundary = sensed and norm(e_oa) == d_o within delta
guard too_close   = sensed and norm(e_oa) < d_o - delta
guard blocked     = dot(u_oa, u_ga) <= 0
guard clear_shot  = dot(u_oa, u_ga) > 0

// u_oa is 0/0 at p = obstacle: the invariant keeps the boundary behaviours well away (as in
// navigation.ha).
let clear_of_obstacle = norm(e_oa) >= d_o / 4

behaviour goal_attraction { velocity = u_ga }
behaviour avoid_obstacle  { velocity = u_oa  invariant clear_of_obstacle }
behaviour follow_cw       { velocity = u_cw  invariant clear_of_obstacle }
behaviour follow_ccw      { velocity = u_ccw  invariant clear_of_obstacle }
behaviour arrived         { velocity = [0, 0] }
behaviour walled          { velocity = [0, 0] }

initial goal_attraction

any -> arrived when at_goal
// Walled off: stop, whatever else holds. At a waypoint that is not the goal, which the memory
// never gives (the waypoint is the goal, a cell ahead, or X̃ itself when walled off): stop too.
// The second also keeps u_ga, 0/0 at the waypoint, defined wherever a later guard reads it; it
// is one comparison, so that the checker learns norm(e_ga) >= arrive past it. `arrived` has no
// edge out, so that a run ends there.
allow overlapping-edges
    goal_attraction -> walled when unreachable
allow overlapping-edges
    goal_attraction -> walled when at_waypoint
allow overlapping-edges
    avoid_obstacle -> walled when unreachable
allow overlapping-edges
    avoid_obstacle -> walled when at_waypoint
allow overlapping-edges
    follow_cw -> walled when unreachable
allow overlapping-edges
    follow_cw -> walled when at_waypoint
allow overlapping-edges
    follow_ccw -> walled when unreachable
allow overlapping-edges
    follow_ccw -> walled when at_waypoint

// Onto the boundary as in navigation.ha: clockwise when that way has the waypoint ahead.
goal_attraction -> follow_cw      when on_boundary and blocked and dot(u_cw, u_ga) > 0
goal_attraction -> follow_ccw     when on_boundary and blocked and dot(u_cw, u_ga) <= 0
goal_attraction -> avoid_obstacle when too_close
avoid_obstacle  -> follow_cw      when on_boundary and dot(u_cw, u_ga) > 0
allow overlapping-edges
    avoid_obstacle -> follow_ccw when on_boundary
// Back to the waypoint as soon as the way to it leads off the obstacle, after `settle`. The
// paper's automaton also asks for progress to the goal since boundary following began (a Bug
// algorithm's termination argument); here the memory's shortest way is the progress, and a
// distance to a waypoint that moves on says nothing of it.
allow overlapping-edges
    follow_cw -> goal_attraction when clear_shot and dwell >= settle
allow overlapping-edges
    follow_ccw -> goal_attraction when clear_shot and dwell >= settle
follow_cw  -> avoid_obstacle when too_close and dwell >= settle
follow_ccw -> avoid_obstacle when too_close and dwell >= settle
