// undefined-value: a variable whose initial value is not a finite number. A parameter with no
// value is reported once, at the parameter, not again at the variable that reads it.
automaton infinite_start

param zero = 0
param bad = ln(-1)
var x: real = ln(0)
var p: vec2 = [1, 1 / zero]
var q: real = bad
var y: real = 2 * zero
// A range bound that is not a finite number.
var r: real = 0 in [ln(-1), 1]
behaviour m {
    der x = 1
    der p = [0, 0]
    der q = 0
    der y = 0
    der r = 0
}
initial m
