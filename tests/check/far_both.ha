// Live only where two variables are both beyond their sample boxes: x and y rise at rate 1
// from 0 and `a -> b` needs x > 300 and y > 300: a run takes it at t = 300 s.
//
// Expected: no `dead-edge`, no `unreachable-behaviour`; every search decided.
automaton far_both

var x: real = 0
var y: real = 0

behaviour a { der x = 1  der y = 1 }
behaviour b { der x = 0  der y = 0 }

initial a

a -> b when x > 300 and y > 300
