// A reactive behaviour set after TangentBug (Kamon, Rivlin and Rimon, 1998), with no map memory:
// it reads what the sensor sees now (docs/language.md, "Ports": `sensor.blocked` and the two
// ends of the boundary that blocks the way to the goal) and keeps one distance and one hand per
// episode of obstacle handling.
//
// - Toward the goal while the straight way to it is free.
// - When it is blocked, choose a way round: of the two ends of the blocking boundary, the one
//   that makes the way via it to the goal shorter, |p − T| + |T − goal|. The choice is taken
//   once per episode and with a margin: where the two ways differ by less than `tie` the
//   counter-clockwise way (the right end, the obstacle on the left) is taken, a rule that does
//   not depend on the last bits of the two lengths, and is the same in a world moved and turned.
// - Skirt: head for the chosen end, passing it at the following distance (the tangent from p to
//   the circle of radius d_o round it), until the way is free again or the robot comes close
//   to the obstacle, for at most `skirt_max`: an end the sensor reports can jump between two
//   points as the robot moves, and heading for each in turn held the robot in place, its
//   command reversed at every step (a random map with 20 % of its 0.5 m cells blocked).
// - Follow the boundary with that hand, at d_o, when the way via the chosen end grows by `rise`
//   (the boundary leads away from the goal: TangentBug's local minimum) or the robot comes
//   within d_o − delta_hit of it, until the way to the goal is free and the robot is nearer the
//   goal than where the episode began (Bug2's leaving rule without the m-line: the distance to
//   the goal where an episode ends drops at every episode). Blocked again before that, the
//   episode goes on as following, with its hand.
// - Turn back once: where following has taken the robot `leash` (or `leash_share` of the
//   distance to the goal where the episode began, if that is longer) farther from the goal than
//   where the episode began, the other hand is taken, once per episode. The ends the sensor sees
//   at 0.5 m seldom show the door of a room, and the hand chosen at the wall is then a guess;
//   a wrong one walked round the whole building (44 times the optimal in a generated rooms
//   world). The leash is a distance, not a time, so that a long corridor that keeps the goal
//   near is walked to its end (turning back on time is what navigation_plus.ha does, and it
//   turns back down corridors of mazes). It grows with the goal's distance: in a larger maze
//   the way round leads farther away before it comes back.
// - Start again after a lap: following that has lasted `lap` while nearer the goal than where
//   the episode began starts a new episode.
automaton tangent

param v0          = 0.05  // speed of the reference point, m/s
param d_slow      = 0.1   // goal attraction slows within this distance of the goal, m
param d_o         = 0.2   // following distance, m
param delta_hit   = 0.02  // skirting turns into following at d_o − delta_hit, m
param delta_leave = 0.01  // following ends only beyond d_o − delta_leave, m
param gain        = 10    // distance regulation while following, 1/m
param closer      = 0.05  // following ends only this much nearer the goal than the episode began, m
param tie         = 0.05  // two ways round that differ by less are a tie, m
param rise        = 0.1   // skirting turns into following when the way via the end grows by this, m
param leash       = 1.5   // following turns back once this much farther from the goal than the start, m
param settle      = 0.5   // skirting and following last at least this, s
param lap         = 400   // following this long, nearer the goal, starts a new episode, s
param leash_share = 0.35  // or, if longer, this share of the goal's distance where the episode began
param skirt_max   = 60    // skirting that lasts this long turns into following, s
param arrive      = 0.01  // stop radius, m

require v0 > 0 and d_slow > 0 and gain >= 0 and closer > 0 and tie >= 0, "speeds, distances and gains are positive"
require 0 < delta_leave and delta_leave < delta_hit and delta_hit < d_o, "0 < delta_leave < delta_hit < d_o"
require settle > 0, "the settling time is a positive time, s"

// Positions within 10 km of the origin, as in navigation.ha: the checker's proofs cover that
// range.
input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.nearest in [-1e4, 1e4]
input sensed:   bool from sensor.detected
input blocked:  bool from sensor.blocked
input left:     vec2 from sensor.tangent_left in [-1e4, 1e4]
input right:    vec2 from sensor.tangent_right in [-1e4, 1e4]

output velocity: vec2 to robot.reference_velocity = [0, 0]

// The episode's way round: 1 by the left end (clockwise round the obstacle, which stays on the
// right), −1 by the right end (counter-clockwise).
var side: real = 1 in [-1, 1]
// The distance to the goal where the episode began, m (3e4 m, beyond any distance in range,
// before the first episode).
var hit_d: real = 3e4 in [0, 3e4]
// The way via the chosen end where skirting began, m.
var via0: real = 0 in [0, 1e5]
// Whether the episode has turned back (0 no, 1 yes).
var flipped: real = 0 in [0, 1]

let e_ga = goal - p
let u_ga = v0 * e_ga / max(norm(e_ga), d_slow)

// The lengths of the two ways round, m, and the choice with its margin.
let via_left  = dist(p, left) + dist(left, goal)
let via_right = dist(p, right) + dist(right, goal)
let choice    = if via_left < via_right - tie then 1 else -1
let via       = if side > 0 then via_left else via_right

// Skirting: toward the chosen end T, turned away from the obstacle by the angle under which the
// circle of radius d_o round T is seen (a quarter turn once within d_o of it).
let end     = if side > 0 then left else right
let to_end  = end - p
let r_end   = norm(to_end)
let aside   = atan2(d_o, sqrt(max(r_end^2 - d_o^2, 0)))
let u_skirt = v0 * rotate(to_end / max(r_end, 0.001), side * aside)

// Following, as in bug2.ha: n the unit vector from the nearest point to p, turned from the
// tangent toward the free side by atan(g), g = gain (d_o − ρ).
let rho      = norm(p - obstacle)
let n        = (p - obstacle) / max(rho, 0.001)
let g        = gain * (d_o - rho)
let u_follow = v0 * rotate(n, -side * (pi / 2 - atan2(g, 1)))

guard at_goal  = norm(e_ga) < arrive
guard close    = sensed and rho < d_o - delta_hit
guard way_free = not blocked and rho > d_o - delta_leave
// How much nearer the goal than where the episode began, m (one expression for the two guards
// that compare it, so that the checker sees at once that they exclude each other).
let gained = hit_d - norm(e_ga)
guard progress = gained > closer
guard strayed  = gained < -max(leash, leash_share * hit_d)
// The way via the chosen end (the straight way where it is free, both ends then being the goal)
// has grown since skirting began: the boundary leads away from the goal (TangentBug's local
// minimum).
guard receding = via > via0 + rise

behaviour to_goal { velocity = u_ga }
behaviour skirt   { velocity = u_skirt }
behaviour follow  { velocity = u_follow }
behaviour arrived { }

initial to_goal

any -> arrived when at_goal
// A new episode where the last one made progress (the first always): the way round is chosen.
to_goal -> skirt when blocked and progress do side := choice, flipped := 0, hit_d := norm(e_ga), via0 := if choice > 0 then via_left else via_right
// Blocked again before the episode made progress: it goes on as boundary following (the second
// edge is the first one's otherwise, so they overlap on purpose).
allow overlapping-edges
    to_goal -> follow when blocked
// Following comes first where the way has grown or skirting has gone on too long, also where
// the way is free.
allow overlapping-edges
    skirt -> follow when close or receding or dwell >= skirt_max
skirt  -> to_goal when way_free and dwell >= settle
follow -> to_goal when way_free and progress and dwell >= settle
follow -> follow  when flipped < 0.5 and strayed do side := -side, flipped := 1
// Following that has gone on for `lap` ends the episode where it is nearer the goal than where
// the episode began (where the way is free, `follow -> to_goal` comes first): a new episode
// chooses a way round what blocks now. Each starts `closer` nearer the goal than the last, so
// there are finitely many. Without it the robot circled a small block inside a pocket whose
// walls kept the way blocked, never straying.
allow overlapping-edges
    follow -> skirt when progress and dwell >= lap do side := choice, flipped := 0, hit_d := norm(e_ga), via0 := if choice > 0 then via_left else via_right
