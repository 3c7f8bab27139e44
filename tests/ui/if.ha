// type: `if c then a else b` takes a `bool` condition and branches of one type.
automaton choices

var x: real = 0
input p: vec2 from robot.position

let k1 = if x then 1 else 2
let k2 = if x > 0 then p else 0
let k3 = if x > 0 then true else x
let k4 = if x > 0 then 1 else if x < -1 then [1, 0] else 2

behaviour m { der x = k1 + k2 + k4 }
initial m
m -> m when k3
