// tangent.ha with a polynomial surface: `spin` turns (x, y) round the origin (x' = -y,
// y' = x), tangent to every circle x² + y² = r², and `spin -> drift` switches on r² = 4;
// `drift` moves straight out (d(x² + y²)/dt = 2 (x² + y²) > 0). Along `spin` the rate of
// x² + y² is 2x(-y) + 2y(x) = 0, which intervals enclose only as a band around 0, so the signs
// of the two flows' rates decide nothing; but sliding on r² = 4 needs `drift` to bring r² back
// below 4, which it never does; and right after `spin -> drift` (r² > 4) the guard back needs
// r² < 4, which `drift` moves only away from. From (1, 0) the run keeps r = 1: no switch in
// 60 s.
//
// x and y have no declared range (`drift` takes them out of any box): the proofs hold for every
// finite x and y; x² + y² overflows where |x| or |y| is beyond 1.34e154, a point where both
// guards trap.
//
// Expected: no `chattering` (the search `spin` ⇄ `drift` proved, `no-sliding`); no `zeno`
// (proved: `once-at-most`); no `instantaneous-cycle` (proved); `undefined-value` for both
// guards (witnessed, x² + y² infinite).
automaton tangent_square

var x: real = 1
var y: real = 0

behaviour spin  { der x = -y  der y = x }
behaviour drift { der x = x   der y = y }

initial spin

spin  -> drift when x * x + y * y > 4
drift -> spin  when x * x + y * y < 4
