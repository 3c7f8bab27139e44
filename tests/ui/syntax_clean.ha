// syntax (negative): every expression level, `if` chains, numbers, strings with escapes, comments, ranges.
automaton every_form

param a = 10_000
param b = .5
param c = 1e-3
param v: vec2 = [1, -2.5]

require not (a < b) or false, "a \"quoted\" message with a \\ backslash"

input p: vec2 from robot.position in [-10, 10] [-5, 5]
input th: real from robot.heading in [-3.15, 3.15]
output u: vec2 to robot.reference_velocity = [0, 0]

var x: real = 0 in [0, 100]
var s: vec2 = v

let w = -a ^ 2 ^ -b * c / 2 + - - 1 - v.x
let r = rotate(unit(s + v), atan2(v.y, v.x)) * 2
let z = clamp(abs(w), min(b, c), max(b, c)) + sqrt(4) + exp(0) + ln(1) + sin(pi) + cos(0) + tan(0)
let k = 1 + (if x < 1 then 2 else if x < 2 then -3 else if th > 0 then 4 else 5) * 2
let kv = if p.x > 0 then p else -p + (if near then s else [1, 2])
let q = sign(th) + norm(p) + dot(p, s) + cross(p, s) + dist(p, s) + angle(r)

guard near = x == 5 within 0.1 and not (th > 1 or th <= -1) and z >= 0 and q == q + 1 within 1

behaviour one { der x = 1   der s = r   u = s / 2   invariant x <= 100 }
behaviour two { der x = -w * dwell + t + k   der s = kv }

initial one do x := 0, s := [0, 0]

one -> two when near and dwell > entry(x) do x := entry(x)
any -> one when x < 0
