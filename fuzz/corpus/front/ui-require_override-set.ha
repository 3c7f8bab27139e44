// require (negative): `--set c=0.5` (in require_override.set) makes the requirement hold.
automaton too_fast

param v0  = 0.05
param c   = 1
param eps = 10

require c / eps <= v0, "obstacle avoidance must not outrun the critical velocity"
require eps > 0, "eps must be positive"

var x: real = 0
behaviour m { der x = v0 }
initial m
//set c=0.5
