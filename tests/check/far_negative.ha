// Live only far below the sample box: x falls at rate 1 from 0 and `a -> b` needs
// x < -5000, so a run takes it at t = 5000 s; the widened search finds a point below -5000.
//
// Expected: no `dead-edge`, no `unreachable-behaviour`; every search decided.
automaton far_negative

var x: real = 0

behaviour a { der x = -1 }
behaviour b { der x = 0 }

initial a

a -> b when x < -5000
