// Must be Zeno: the bouncing ball. The times of the bounces accumulate at
// t* = sqrt(2 h0 / g) (1 + 2 e / (1 - e)) = 4.0637 s for h0 = 1 m, e = 0.8.
automaton bouncing_ball

param g = 9.81
param e = 0.8

var h: real = 1 in [-1, 2]
var v: real = 0 in [-10, 10]

behaviour fall {
    der h = v
    der v = -g
    invariant h >= 0
}

initial fall

fall -> fall when h <= 0 and v < 0 do v := -e * v
