// cycle: definitions, guards and parameters cannot depend on themselves.
automaton loops

param a = b + 1
param b = a * 2
var x: real = 0

let e = f + x
let f = g2 * 2
guard g1 = g1 and x > 0
let g2 = e

behaviour m { der x = e }
initial m
m -> m when g1
