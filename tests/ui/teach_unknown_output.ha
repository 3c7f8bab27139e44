// An unknown output in a behaviour: the message names the outputs there are.
automaton outs
output velocity: vec2 to robot.reference_velocity = [0, 0]
behaviour b { speed = [1, 0] }
initial b
