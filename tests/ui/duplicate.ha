// duplicate: one namespace; no name, line, assignment, port binding or `initial` twice.
automaton twice

param x = 1
var x: real = 0
var y: real = 0
output u: vec2 to robot.reference_velocity
output w: vec2 to robot.reference_velocity

behaviour b {
    der y = 1
    der y = 2
    u = [0, 0]
    u = [1, 1]
    w = [0, 0]
}

initial b
initial b

b -> b when y > 1 do y := 0, y := 1
