// Must flag `undefined-value`: a real input from a port without a domain (the heading) may be
// negative, so sqrt of it may be NaN; beside clearance_domain.ha, which reads a distance.
automaton undefined_no_domain

input heading: real from robot.heading

output velocity: vec2 to robot.reference_velocity = [0, 0]

behaviour go { velocity = [0, sqrt(heading)] }

initial go
