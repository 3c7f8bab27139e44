// missing-output (negative): the output's default covers the behaviours that do not set it.
automaton quiet

input p: vec2 from robot.reference
output u: vec2 to robot.reference_velocity = [0, 0]

behaviour moving { u = -p }
behaviour still { }

initial moving
moving -> still when norm(p) < 0.1
