// Must flag `undefined-value`: ln(x) in the flow domain of `a`, which includes x <= 0.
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
