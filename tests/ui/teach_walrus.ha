// `:=` is for resets; in a behaviour an output is set with `=` and a variable flows with `der`.
automaton walrus
param k = 1
output u: vec2 to robot.reference_velocity = [0, 0]
behaviour b { u := [k, 0] }
initial b
