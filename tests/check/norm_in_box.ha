// norm(p) over p in [-5, 5]² is at most 5√2 ≈ 7.07: the guard `norm(p) > 7.5` can never hold,
// and a sum of squares, `x * x + y * y` or `dot(p, p)`, is never negative, so its square root
// is defined everywhere (an enclosure that rounded 0 + 0 below 0, or took `x * x` for a
// product of two independent factors, said "may be NaN" and proved neither).
//
// Expected: `dead-edge` for both edges `a -> far` (proved), `unreachable-behaviour`
// for `far` (proved); no `undefined-value`; every search decided.
automaton norm_in_box

var p: vec2 = [1, 2] in [-5, 5]
var r: real = 0 in [0, 100]

behaviour a {
    der p = [0, 0]
    der r = sqrt(p.x * p.x + p.y * p.y) + sqrt(dot(p, p)) + sqrt(p.x ^ 2 + p.y ^ 2) - 3 * norm(p)
}
behaviour far { der p = [0, 0]  der r = 0 }

initial a

a -> far when norm(p) > 7.5
a -> far when sqrt(p.x * p.x + p.y * p.y) > 7.5
