// exact-equality: `==` and `!=` between reals in guards and invariants (and none in requirements
// or the fat comparison).
automaton exact

param h0 = 1
require h0 == 1, "exact comparison of parameters is fine"
var h: real = h0
var v: real = 0

guard ground = h == 0
guard moving = v != 0

behaviour fall { der h = v  der v = -9.81  invariant h != -1 }
behaviour rest { }
initial fall
fall -> rest when ground and moving
fall -> fall when h == 0 within 0.001
