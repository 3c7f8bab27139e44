// Must be Zeno: two water tanks (as in water_tanks.ha) that drain at unequal rates v1 != v2.
// In the cycle fill1 -> fill2 -> fill1 an interval in fill1 is (w - v2)/v2 = 3/7 of the
// interval in fill2 before it, and an interval in fill2 is (w - v1)/v1 = 2/3 of the interval in
// fill1 before it: the ratios of successive intervals alternate, and every round of the cycle
// takes 3/7 · 2/3 = 2/7 of the one before. The total water falls at v1 + v2 - w in either
// behaviour and both tanks are empty at the accumulation point, so
//   t* = (x1(0) + x2(0)) / (v1 + v2 - w) = 1.5 / 0.3 = 5 s.
// (By the rounds: 0.714286 s in fill1, then 2.142857 s in fill2, then rounds of 2/7 of the one
// before: 0.714286 + 2.142857 (1 + 3/7) / (1 - 2/7) = 5 s.)
// Expected: `zeno` (witnessed, accumulation at 5 s, ratio 2/7 per round of two switches);
// `instantaneous-cycle` (witnessed at x1 = x2 = 0, where both guards hold: the accumulation
// point, a corner of the ranges; the executor started there stops with `instantaneous-cycle`
// at t = 0); no `chattering` (proved: near the corner `x2 <= 0` is held on its surface only
// with the share α = (w - v2)/w = 0.3 of the time in fill1, `x1 <= 0` only with α = v1/w =
// 0.6, so no run slides there for a time; the switching only accumulates).
automaton unequal_tanks

param w  = 1.0
param v1 = 0.6
param v2 = 0.7

var x1: real = 1 in [0, 5]
var x2: real = 0.5 in [0, 5]

behaviour fill1 {
    der x1 = w - v1
    der x2 = -v2
    invariant x2 >= 0
}
behaviour fill2 {
    der x1 = -v1
    der x2 = w - v2
    invariant x1 >= 0
}

initial fill1

fill1 -> fill2 when x2 <= 0
fill2 -> fill1 when x1 <= 0
