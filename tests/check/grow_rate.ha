// Two behaviours go back and forth between x = 0 and x = 1 at speed v, and each edge triples v
// (no range on v). Round k (two switches) takes 2 / 3^(2k+1)·... : the first leg, at v₀ = 1,
// takes 1 s, each next one a third of the one before, so the switching times accumulate at
// t* = 1 + 1/3 + 1/9 + … = 1 / (1 − 1/3) = 1.5 s; `hexa run` stops it there as Zeno. Over
// floats v is below f64::MAX, which once gave a false non-Zeno certificate ("every round takes
// at least 5.5627e-309 s … at most 1.7977e308 per second"): a bound of the float format, not of
// the model.
//
// Expected: `zeno` (witnessed, accumulation at t* ≈ 1.5 s); no non-Zeno certificate;
// `undefined-value` for each reset that multiplies `v` (witnessed: it overflows
// where |v| > f64::MAX / 3).
automaton grow_rate

var x: real = 0
var v: real = 1

behaviour up   { der x = v }
behaviour down { der x = -v }

initial up

up -> down when x >= 1 do v := 3 * v
down -> up when x <= 0 do v := 3 * v
