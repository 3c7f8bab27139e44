// shadowed-builtin: `param limit` written before `limit(v, m)` became a built-in still checks;
// the parameter shadows the function (a note, not a warning).
automaton capped

param limit = 0.3

input p:    vec2 from robot.reference
input goal: vec2 from scenario.goal

output velocity: vec2 to robot.reference_velocity = [0, 0]

behaviour go      { velocity = min(norm(goal - p), limit) * unit(goal - p) }
behaviour arrived { velocity = [0, 0] }

initial go

go -> arrived when norm(goal - p) < 0.1
