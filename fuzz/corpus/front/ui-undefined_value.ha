// undefined-value: a parameter whose value is not a finite number.
automaton infinite

param zero = 0
param k = 1 / zero
param n = ln(-1)
var x: real = 0
behaviour m { der x = k + n }
initial m
// Every operation propagates NaN, and clamp with lo > hi is undefined (docs/semantics.md).
param _c = clamp(5, 3, 1)
param _mn = min(ln(-1), 1)
param _sg = sign(ln(-1))
param _q = ln(-1) < 0
require sqrt(-1) < 1, "a requirement that compares a NaN"
param _ok = clamp(5, 1, 3) + atan2(0, 0) + 0 ^ 0
