// Must not flag `undefined-value`: the edge leaves before x reaches 0.5, so ln(x) and 1/x are
// defined in the flow domain of `a` (proved).
automaton undefined_guarded

var x: real = 1 in [-1, 1]
var y: real = 0 in [-100, 100]

behaviour a {
    der x = -1
    der y = ln(x) + 1 / x
}
behaviour b { der x = 0 }

initial a

a -> b when x <= 0.5
