// unknown-name: names, functions, behaviours and ports that do not exist.
automaton lost

param speed = 1
var x: real = 0
input goal: vec2 from scenario.goals

behaviour go { der x = sped + nrm(goal) }

initial og

go -> stop when x > 1
