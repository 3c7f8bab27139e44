// Must not flag `undefined-value`: `sensor.goal_clearance` is a distance, at least 0 in every run
// (its port's domain, docs/language.md), so sqrt of it is defined with no declared range.
automaton clearance_domain

input clear: real from sensor.goal_clearance

output velocity: vec2 to robot.reference_velocity = [0, 0]

behaviour go { velocity = [0, sqrt(clear)] }

initial go
