// A reset that overflows only far outside the sample box: v := 1e300 · v is infinite for
// |v| > 1.7977e308 / 1e300 ≈ 1.8e8, and v has no declared range. Each round of `a` ⇄ `b`
// multiplies v by 1e300 on the way to `b`: from v = 1 the second such reset overflows
// (1e300 · 1e300), which a run stops as an undefined value at t = 3 s (each behaviour holds
// 1 s, the timers).
//
// Expected: `undefined-value` (witnessed, |v| > 1.8e8); no `zeno` (timer certificates).
automaton far_overflow

var v: real = 1

behaviour a { der v = 0 }
behaviour b { der v = 0 }

initial a

a -> b when dwell >= 1 do v := 1e300 * v
b -> a when dwell >= 1
