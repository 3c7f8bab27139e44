// A pair whose way back compares with a variable that the way in sets: `back` reads `mark`,
// which `a -> b` sets. Sliding needs `back` to hold near where `a -> b` fires (x = 1), and it
// needs x < 0.5 there: after the jump, with what the surface x = 1 says of x, `back` has no
// point. The jump's reset does not touch x, so what the surface says of it holds after it.
//
// Expected: no `chattering` (the absence proved), no `zeno` (a hysteresis gap of 0.5 at rate 1:
// every round takes 0.5 s at least). `range-broken` twice (witnessed): the flow of `b` at
// x = -10 where mark = -10 (so `back` is false), and then, x's range no assumption, `a -> b`
// at x = 100 sets mark := 100, outside [-10, 10].
automaton apart_after_reset

var x: real = 0 in [-10, 10]
var mark: real = 0 in [-10, 10]

guard back = x < 0.5 and x < mark

behaviour a { der x = 1 }
behaviour b { der x = -1 }

initial a

a -> b when x > 1 do mark := x
b -> a when back
