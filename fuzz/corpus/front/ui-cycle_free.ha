// cycle (negative): definitions may use later ones, as long as nothing loops.
automaton ordered

param a = b + 1
param b = 2
var x: real = 0

let e = f + x
let f = g * a
let g = 2
guard late = early and x > 0
guard early = e > 1

behaviour m { der x = e }
initial m
m -> m when late
