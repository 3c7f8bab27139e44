// The paper's navigation automaton (its Fig. 10), Table 2, simulation I.
automaton navigation

param v0     = 0.05  // critical velocity, m/s
param zeta   = 10000
param c      = 0.5
param eps    = 10
param lambda = 1
param d_o    = 0.2   // safety distance, m
param delta  = 0.01  // fat-guard half width, m
param arrive = 0.01  // stop radius, m
param settle = 0.5   // boundary following before it may end, s (0: the paper's automaton)

require c / eps <= v0, "obstacle avoidance must not outrun the critical velocity"
require settle >= 0, "the settling time is a time, s"

// Positions are within 10 km of the origin: the checker's proofs cover that (a run outside it
// is warned about and goes on); without a range they cover every finite number, where
// goal - p can overflow.
input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.obstacle in [-1e4, 1e4]
input sensed:   bool from sensor.detected

output velocity: vec2 to robot.reference_velocity

let e_ga  = goal - p
let e_oa  = obstacle - p
let u_ga  = v0 * (1 - exp(-zeta * norm(e_ga)^2)) / norm(e_ga) * e_ga
let u_oa  = -(c / (norm(e_oa)^2 + eps)) / norm(e_oa) * e_oa
let u_cw  = lambda * rotate(u_oa, -pi / 2)
let u_ccw = lambda * rotate(u_oa, pi / 2)

guard at_goal     = norm(e_ga) < arrive
guard on_boundary = sensed and norm(e_oa) == d_o within delta
guard too_close   = sensed and norm(e_oa) < d_o - delta
guard blocked     = dot(u_oa, u_ga) <= 0
guard progress    = norm(e_ga) < entry(norm(e_ga))
guard clear_shot  = dot(u_oa, u_ga) > 0

// u_oa is 0/0 at p = obstacle, a point of the flow domains of the three behaviours that use
// it (`hexa check` finds it; an edge leaves at `too_close` only when the obstacle is sensed,
// and `clear_shot` is tried first). A run keeps to about d_o from the obstacle, so the
// invariant excludes the point with a wide margin: a run that came within d_o / 4 would stop
// (`blocked`) instead of computing the undefined direction.
let clear_of_obstacle = norm(e_oa) >= d_o / 4

behaviour goal_attraction { velocity = u_ga }
behaviour avoid_obstacle  { velocity = u_oa  invariant clear_of_obstacle }
behaviour follow_cw       { velocity = u_cw  invariant clear_of_obstacle }
behaviour follow_ccw      { velocity = u_ccw  invariant clear_of_obstacle }
behaviour arrived         { velocity = [0, 0] }

initial goal_attraction

// From goal attraction onto the boundary: clockwise when that way has the goal ahead, else
// counter-clockwise. The paper tests the second with dot(u_ccw, u_ga) >= 0; since u_ccw = -u_cw
// it is written here as the first test's complement. In floating point, rotations by pi/2 and
// -pi/2 are not exact negatives (cos of the rounded pi/2 is 6e-17): heading straight at an
// obstacle point (u_oa against u_ga), both of the paper's dot products came out just below 0,
// neither edge fired, and the robot went on into the circle to `too_close` (it did on the
// deadlock and maze maps). The complement makes
// the two edges exclusive and one of them fire, which `hexa check` proves.
any             -> arrived        when at_goal
goal_attraction -> follow_cw      when on_boundary and blocked and dot(u_cw, u_ga) > 0
goal_attraction -> follow_ccw     when on_boundary and blocked and dot(u_cw, u_ga) <= 0
goal_attraction -> avoid_obstacle when too_close
avoid_obstacle  -> follow_cw      when on_boundary and dot(u_cw, u_ga) > 0
// On the boundary, clockwise when that way has the goal ahead, else counter-clockwise: the
// second edge is the first one's otherwise, so they overlap on purpose.
allow overlapping-edges
    avoid_obstacle -> follow_ccw when on_boundary
// A clear shot comes first, also inside the safety circle: then the goal lies away from the
// obstacle (dot(u_oa, u_ga) > 0), and attraction to it leaves the circle too.
allow overlapping-edges
    follow_cw -> goal_attraction when progress and clear_shot and dwell >= settle
allow overlapping-edges
    follow_ccw -> goal_attraction when progress and clear_shot and dwell >= settle
// Boundary following lasts at least `settle`: the paper's automaton has no such wait (it is
// `--set settle=0`). Without it nothing bounds how fast the automaton may switch, and it does:
// in a concave corner (examples/scenarios/corner.toml) it went between obstacle avoidance and
// boundary following every step or two and stayed pinned there. With it, every cycle of the
// automaton passes a boundary following that lasts `settle`, which `hexa check` proves (no
// Zeno run, no chattering); the corner run gets out and arrives. In 0.5 s boundary following
// moves the reference point about 2.5 cm, along the boundary. Each boundary following on the
// paper's maps lasts 7 s or more: their runs are the same, row for row.
follow_cw  -> avoid_obstacle when too_close and dwell >= settle
follow_ccw -> avoid_obstacle when too_close and dwell >= settle
