// A closed automaton with no robot: a ball dropped from 1 m, bouncing with restitution e.
// It follows no figure of the paper: it is the closed example of `docs/language.md`, kept for
// comparison.
automaton bouncing_ball

param g = 9.81
param e = 0.8

var h: real = 1
var v: real = 0

behaviour fall {
    der h = v
    der v = -g
    invariant h >= 0
}

initial fall

fall -> fall when h <= 0 and v < 0 do v := -e * v
