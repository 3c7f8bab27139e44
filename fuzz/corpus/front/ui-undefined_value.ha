// undefined-value: a parameter whose value is not a finite number.
automaton infinite

param zero = 0
param k = 1 / zero
param n = ln(-1)
var x: real = 0
behaviour m { der x = k + n }
initial m
