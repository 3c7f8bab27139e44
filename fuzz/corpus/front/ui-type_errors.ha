// type: the typing rules of `docs/language.md`, with no implicit conversion.
automaton mistyped

param k = 2
param v: vec2 = 1
var x: real = 0
var b: bool = false
var s: vec2 = [0, 0]
input p: vec2 from robot.position
input heading: vec2 from robot.heading

let e1 = p == s
let e2 = x + true
let e3 = p * p
let e4 = norm(x)
let e5 = dot(p)
let e6 = not x
let e7 = x.x
let e8 = norm
let e9 = k(1)
guard g = x + 1

behaviour m {
    der x = s
    der b = true
    invariant x
}

initial m

m -> m when x do s := 1
m -> m when dist(p, s) == 0 within s and e1 and e2 > 0 and e3 > 0 and e4 > e5 and e6 and e7 > e8 and e9 > 0 and g and v.x > 0 and heading.x > 0
