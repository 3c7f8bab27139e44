// Whether the robot heads for the goal: the goal's distance from the line through the start
// and the robot, line_dist(goal, start, p), is 0/0 at p = start (no line), at a single point no
// sample lands on. The partiality column of `line_dist` gives its case (a = b), and Newton
// steps onto p = start find it in `seek`, where the guard reads it unguarded. `aside` reads it
// only where the start and the robot are apart, as bug2's m-line does (`if dist(start, p) >
// band then … else false`), and is not flagged.
//
// Expected: `undefined-value` at the guard of `seek -> near` (witnessed: p = start); none for
// `aside -> near` (proved defined where it is tried); `overlapping-edges` for seek's two edges;
// every search decided.
automaton line_dist_undefined

param start = [1, 2]
param goal  = [6, 5]
param band  = 0.5

input p:      vec2 from robot.reference in [-10, 10]
input sensed: bool from sensor.detected

output velocity: vec2 to robot.reference_velocity = [0, 0]

behaviour seek  { }
behaviour aside { }
behaviour near  { }

initial seek

seek  -> near  when line_dist(goal, start, p) < band
seek  -> aside when sensed
aside -> near  when if dist(start, p) > band then line_dist(goal, start, p) < band else false
