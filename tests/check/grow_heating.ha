// A heater whose power doubles at each switch-on: the temperature T rises at rate r from 18 to
// 22, then falls at rate r back to 18, and `cool -> heat` doubles r. With r₀ = 1 a round (a rise
// and a fall) takes 8 s and each next one half the one before: the switching times accumulate
// at t* = 8 · (1 + 1/2 + 1/4 + …) = 16 s; `hexa run` stops it as Zeno at t ≈ 16 s.
// The rate r has no range: over floats it is below f64::MAX, which bounds nothing in the model.
//
// Expected: `zeno` (witnessed, accumulation at t* ≈ 16 s); no non-Zeno certificate;
// `undefined-value` for each reset that multiplies `r` (witnessed: it overflows
// where |r| > f64::MAX / 2).
automaton grow_heating

var T: real = 18
var r: real = 1

behaviour heat { der T = r }
behaviour cool { der T = -r }

initial heat

heat -> cool when T >= 22
cool -> heat when T <= 18 do r := 2 * r
