// missing-output: a behaviour that sets no value for an output without a default.
automaton silent

input p: vec2 from robot.reference
output u: vec2 to robot.reference_velocity

behaviour moving { u = -p }
behaviour still { }

initial moving
moving -> still when norm(p) < 0.1
