// Must flag `dead-edge` (and `unreachable-behaviour` for `never`) and no `undefined-value`:
// sin and rotate of huge angles (x can be anything: max(x, 1e300) is at least 1e300) stay in
// [-1, 1] and keep a vector's length (p decays, at a rate of a huge angle's sine: it keeps its range). The interval sine of such an argument once spun forever on
// a counter too large to step by 1, and `hexa check` hung.
automaton huge_trig

var x: real = 0
var a: real = 0
var p: vec2 = [1, 0] in [-1, 1]

behaviour spin {
    der x = sin(max(x, 1e20)) + cos(max(x, 1e300))
    der a = 1
    der p = -p * (1 + sin(max(a, 1e300))^2)
}
behaviour never { der x = 0 }

initial spin

spin -> never when sin(max(x, 1e300)) > 1.5 or norm(rotate(p, max(a, 1e20))) > 3
