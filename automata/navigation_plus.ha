// The paper's navigation automaton (navigation.ha with `settle = 0`, its Fig. 10) with what a
// concave corner showed (examples/scenarios/corner.toml): started inside a corner, facing it,
// the paper's automaton is pinned there until the time limit. Too close to both walls, it avoids, meets the safety
// circle and picks afresh, at every entry to boundary following, the direction that turns
// toward the goal, which leads along one wall into the other; there it is too close again, and
// so on (about 29,500 switches in 200 s, the robot stepping to and fro).
//
// The fix: an *episode* of obstacle handling (from leaving goal attraction until returning to
// it) keeps one following direction, chosen once, when the safety circle is first met, as the
// paper chooses it; and progress is measured against the distance to the goal where the
// episode began. With one hand kept, a wall follower turns round a concave corner (the second
// wall is followed away from the corner) instead of turning back into it.
//
// What the comparison study (docs/studies.md) showed next, and the fixes:
// - Turning back. Most of navigation.ha's failures in rooms and mazes follow a wall the long
//   way round: the direction that turns toward the goal at the hit point leads into a corner
//   and round the room, while the wall's end was a few centimetres the other way. Like a
//   searcher on a line who does not know which way the way out lies, the robot turns back
//   after `leash0` seconds of following, and doubles the leash at every turn: it finds the
//   nearer way round within a bounded multiple of its length.
// - A clear shot with a margin, after a settling time. Among clutter, the nearest point jumps
//   between two obstacles where the robot crosses the line halfway between them, and the robot
//   slid along that line switching between attraction and following tens of thousands of
//   times a second. It leaves following only when the goal lies at least about 6 degrees on the
//   free side of the surface dot(u_oa, u_ga) = 0 (a hysteresis band: it entered at dot <= 0),
//   and only after `settle` seconds of following.
// Everything else is navigation.ha's: the same controllers, guards and parameters (Table 2,
// simulation I). (navigation.ha's own `settle` also gets it out of the corner, by following for
// at least 0.5 s; this file keeps its direction instead, and waits `settle` too.)
automaton navigation_plus

param v0     = 0.05  // critical velocity, m/s
param zeta   = 10000
param c      = 0.5
param eps    = 10
param lambda = 1
param d_o    = 0.2   // safety distance, m
param delta  = 0.01  // fat-guard half width, m
param arrive = 0.01  // stop radius, m
param leash0 = 80    // following before the first turn back, s (4 m at v0)
param margin = 0.1   // the clear shot's margin: the cosine of the goal's angle off the surface
param settle = 1     // following before leaving for the goal, s

require c / eps <= v0, "obstacle avoidance must not outrun the critical velocity"
require leash0 >= 1, "the first leash must be a second at least"
require margin >= 0 and margin < 1, "the margin is a cosine in [0, 1)"
require settle >= 0, "the settling time is a time, s"

// Positions are within 10 km of the origin, as in navigation.ha (the checker's proofs cover
// that range; without one, goal - p can overflow).
input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.obstacle in [-1e4, 1e4]
input sensed:   bool from sensor.detected

output velocity: vec2 to robot.reference_velocity

// The episode's following direction: 1 counter-clockwise, -1 clockwise, 0 not chosen yet.
var hand: real = 0 in [-1, 1]
// The distance to the goal where the episode began, m.
var hit_d: real = 0
// Following since the last turn back, s, and how long to follow before the next one, s (the
// leash doubles at each turn up to 1e7 s, so that both keep their ranges, which the checker
// holds the file to).
var walked: real = 0 in [0, 1e7]
var leash:  real = 80 in [1, 1e7]

let e_ga = goal - p
let e_oa = obstacle - p
let u_ga = v0 * (1 - exp(-zeta * norm(e_ga)^2)) / norm(e_ga) * e_ga
let u_oa = -(c / (norm(e_oa)^2 + eps)) / norm(e_oa) * e_oa
let u_cw = lambda * rotate(u_oa, -pi / 2)

guard at_goal     = norm(e_ga) < arrive
guard on_boundary = sensed and norm(e_oa) == d_o within delta
guard too_close   = sensed and norm(e_oa) < d_o - delta
guard blocked     = dot(u_oa, u_ga) <= 0
guard progress    = norm(e_ga) < hit_d
guard clear_shot  = dot(u_oa, u_ga) > margin * norm(u_oa) * norm(u_ga)
guard unchosen    = abs(hand) < 0.5

// u_oa is 0/0 at p = obstacle, in the flow domains of the behaviours that use it: as in
// navigation.ha, an invariant excludes the point with a wide margin (a run keeps to about d_o).
let clear_of_obstacle = norm(e_oa) >= d_o / 4

behaviour goal_attraction { velocity = u_ga }
behaviour avoid_obstacle  { velocity = u_oa  invariant clear_of_obstacle }
behaviour follow {
    velocity = lambda * rotate(u_oa, hand * pi / 2)
    der walked = 1
    invariant clear_of_obstacle
}
behaviour arrived { velocity = [0, 0] }

initial goal_attraction

// As in navigation.ha, the paper's dot(u_ccw, u_ga) >= 0 for the second edge is written as the
// first test's complement: on the boundary, exactly one of the two fires.
any             -> arrived        when at_goal
goal_attraction -> follow         when on_boundary and blocked and dot(u_cw, u_ga) > 0 do hand := -1, hit_d := norm(e_ga), walked := 0, leash := leash0
goal_attraction -> follow         when on_boundary and blocked and dot(u_cw, u_ga) <= 0 do hand := 1, hit_d := norm(e_ga), walked := 0, leash := leash0
goal_attraction -> avoid_obstacle when too_close do hand := 0, hit_d := norm(e_ga), walked := 0, leash := leash0
avoid_obstacle  -> follow         when on_boundary and unchosen and dot(u_cw, u_ga) > 0 do hand := -1
// Clockwise when that way has the goal ahead, else counter-clockwise: the second edge is the
// first one's otherwise, so they overlap on purpose.
allow overlapping-edges
    avoid_obstacle -> follow when on_boundary and unchosen do hand := 1
avoid_obstacle -> follow when on_boundary and not unchosen
// A clear shot comes first, also inside the safety circle: then the goal lies away from the
// obstacle (dot(u_oa, u_ga) > 0), and attraction to it leaves the circle too.
allow overlapping-edges
    follow -> goal_attraction when progress and clear_shot and dwell >= settle
// As in navigation.ha, following lasts `settle` before it ends (here also for `too_close`):
// every cycle then takes that long, which `hexa check` proves.
follow -> avoid_obstacle when too_close and dwell >= settle
// Turn back: the other hand, the leash doubled; leaving the obstacle comes first.
allow overlapping-edges
    follow -> follow when walked >= leash do hand := -hand, walked := 0, leash := min(2 * leash, 1e7)
