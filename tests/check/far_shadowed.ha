// An edge that looks shadowed inside the sample box and is not: `a -> c` needs x > 800, where
// no sample of x's box [-100, 100] lies, and `a -> b` before it needs x > 500 and y < 0. Where
// y >= 0 and x > 800 only `a -> c` holds (x = 1000, y = 1: a run from there takes it at once);
// where y < 0 both hold.
//
// Expected: `overlapping-edges` (witnessed, x > 800 and y < 0); no `dead-edge`, no
// `shadowed-edge`, no `unreachable-behaviour`; every search decided.
automaton far_shadowed

var x: real = 0
var y: real = 1

behaviour a { der x = 1  der y = 0 }
behaviour b { der x = 0  der y = 0 }
behaviour c { der x = 0  der y = 0 }

initial a

a -> b when x > 500 and y < 0
a -> c when x > 800
