// A trap for a proof that rests on a range through another variable: y follows x (a reset
// y := x at each switch), x is declared in [0, 1] but `a` moves it past 1 before `a -> b`
// (which needs x >= 2). Only y's reset reads x, and y's own range [0, 1] is what a dead-edge
// proof of `b -> c when y > 1.5` rests on: it holds only while x keeps its range. The run takes
// `b -> c`: x reaches 2 at t = 2 s, y := 2 > 1.5 (`hexa run` ends in `c` at t = 2 s).
//
// Expected: `range-broken` at x's flow (witnessed: x = 1, rate 1); then, x's range no
// assumption, `range-broken` at y's reset (witnessed outside x's sample box: x ≥ 2 gives
// y := x > 1), so y's range is no assumption either; no `dead-edge`, no
// `unreachable-behaviour`.
automaton range_trap_entry

var x: real = 0 in [0, 1]
var y: real = 0 in [0, 1]

behaviour a { der x = 1 }
behaviour b { der x = 0 }
behaviour c { der x = 0 }

initial a

a -> b when x >= 2 do y := x
b -> c when y > 1.5
