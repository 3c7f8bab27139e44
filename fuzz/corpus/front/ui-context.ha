// context: names and constructs used where they have no meaning.
automaton misplaced

param k = 1
param bad1 = x + t
param bad2 = entry(k)
var x: real = dwell
var y: real = 0
input p: vec2 from robot.position
output u: vec2 to robot.reference_velocity

require norm(p) > k, "inputs have no value when requirements are checked"

let e = entry(entry(x))

behaviour m {
    der k = 1
    x = 2
    u = p
}
behaviour n { u = u }

initial m do x := entry(x), y := via

m -> n when e > 0 do p := [0, 0]
n -> p when true
let via = entry(x) + 1
m -> m when false do x := via
