// override: `--set` (in override.set) names a parameter that does not exist, gives a vec2 to a
// real, and names a variable.
automaton overridden

param gain = 1
param target: vec2 = [1, 1]
var x: real = 0

behaviour m { der x = gain * norm(target) }
initial m
//set gian=2
//set gain=[1, 2]
//set x=1
//set target=[2, 3]
