// context: an initial value read from an input is set in the initial resets; the help says how.
automaton bug2_start

input p: vec2 from robot.reference
output u: vec2 to robot.reference_velocity = [0, 0]

var start: vec2 = p

behaviour go { }
initial go
