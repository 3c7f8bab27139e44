// unused: parameters, inputs, definitions and guards that nothing uses.
automaton idle

param k = 1
param spare = 2
param _kept = 3
input p: vec2 from robot.position
input g: vec2 from scenario.goal
var x: real = 0
let e = norm(p) * k
let waste = 2 * k
guard never = x > 100

behaviour m { der x = e }
initial m
