// syntax: an `if` without `else`, and a `then` missing.
automaton unfinished

var x: real = 0

let k1 = if x > 0 then 1
let k2 = if x > 0 1 else 2
let k3 = if x > 0 then 1 else

behaviour m { der x = 1 }
initial m
