// Must be Zeno: the two water tanks of Johansson, Egerstedt, Lygeros and Sastry (1999). Inflow
// w goes to one tank at a time; each drains at v; the inflow switches to the tank that reaches
// its floor. With w < v1 + v2 the switching times accumulate: from x = (1, 1) the rounds take
// 2, 3, 1.5, 0.75, ... s, so t* = 2 + 3 / (1 - 0.5) = 8 s.
// Expected: `zeno` (witnessed, accumulation at 8 s); `instantaneous-cycle` (witnessed at
// x1 = x2 = 0, the accumulation point, where both guards hold and fire in turn without end:
// the executor started there stops with `instantaneous-cycle` at t = 0); no `chattering`
// (proved: near the corner `x2 <= 0` is held on its surface only with the share α = 1/3 of
// the time in fill1, `x1 <= 0` only with α = 2/3; the switching only accumulates).
automaton water_tanks

param w  = 0.75
param v1 = 0.5
param v2 = 0.5
param r1 = 0
param r2 = 0

var x1: real = 1 in [0, 5]
var x2: real = 1 in [0, 5]

behaviour fill1 {
    der x1 = w - v1
    der x2 = -v2
    invariant x2 >= r2
}
behaviour fill2 {
    der x1 = -v1
    der x2 = w - v2
    invariant x1 >= r1
}

initial fill1

fill1 -> fill2 when x2 <= r2
fill2 -> fill1 when x1 <= r1
