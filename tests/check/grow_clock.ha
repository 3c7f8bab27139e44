// A clock whose rate grows: `tick -> tock` resets c := 0, both behaviours run it at rate w, and
// `tock -> tick` needs c >= 1 and multiplies w by 4. `tick` is left at once (c >= 0), so round k
// takes the time c needs to reach 1 at w = 4^k, 4^-k s: rounds of 1, 1/4, 1/16, … s accumulate at
// t* = 1 / (1 − 1/4) = 4/3 s; `hexa run` stops it as Zeno there. The clock argument needs a
// bound on the rate: w has none but the float format's, so no certificate may be given.
//
// Expected: `zeno` (witnessed, accumulation at t* ≈ 1.3333 s); no non-Zeno certificate;
// `undefined-value` for each reset that multiplies `w` (witnessed: it overflows
// where |w| > f64::MAX / 4).
automaton grow_clock

var c: real = 0
var w: real = 1

behaviour tick { der c = w }
behaviour tock { der c = w }

initial tick

tick -> tock when c >= 0 do c := 0
tock -> tick when c >= 1 do w := 4 * w
