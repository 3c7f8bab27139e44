// shadowed-builtin: a behaviour named `limit` still checks; `initial limit` and the edges name
// the behaviour.
automaton braking

input p:    vec2 from robot.reference
input goal: vec2 from scenario.goal

output velocity: vec2 to robot.reference_velocity = [0, 0]

behaviour go    { velocity = 0.3 * unit(goal - p) }
behaviour limit { velocity = 0.05 * unit(goal - p) }
behaviour stop  { velocity = [0, 0] }

initial go

go -> limit when norm(goal - p) < 1
limit -> stop when norm(goal - p) < 0.1
