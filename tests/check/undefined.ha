// Must flag `undefined-value`: ln(x) in the flow domain of `a`, which includes x <= 0.
// And `range-broken` for y (witnessed at y = -100, x = 0.5: the rate ln 0.5 points out), its
// range at 100 proved kept: ln x is at most 0 where it is defined, and where x < 0 it is
// undefined at every point (the run stops), so no rate there points out.
automaton undefined

var x: real = 1 in [-1, 1]
var y: real = 0 in [-100, 100]

behaviour a {
    der x = -1
    der y = ln(x)
}
behaviour b { der x = 0 }

initial a

a -> b when x <= -0.5
