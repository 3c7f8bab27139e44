// `spin` turns the state round the origin, tangent to the circle |p| = 1 that `spin -> drift`
// switches on, and `drift` moves straight out. A comparison of |p| moved by a flow tangent to
// its surface has a rate enclosure around 0 on every box, so the signs of the two flows'
// rates prove nothing there; but the guard of `spin -> drift` is that one comparison, and
// sliding on it needs `drift` to turn it false again, while `drift` moves |p| only out
// (d|p|/dt = p·p/|p| = |p| >= 1 near the circle): no sliding point.
//
// Right after `spin -> drift` (|p| > 1) the guard back needs |p| < 1, which `drift` moves
// only away from: the cycle goes round once at most. The run from p = (1, 0) keeps |p| = 1
// and never leaves `spin`.
//
// p has no declared range (`drift` takes it out of any box): the proofs hold for every finite
// p. There the norm overflows (|p| above f64::MAX, each axis beyond 1.27e308), a point where
// both guards trap.
//
// Expected: no `chattering` finding; the search `spin` ⇄ `drift` proved (`no-sliding`); no
// `zeno`, proved (`once-at-most`); `undefined-value` for both guards (witnessed, the norm
// infinite).
automaton tangent

var p: vec2 = [1, 0]

behaviour spin  { der p = rotate(p, pi / 2) }
behaviour drift { der p = p }

initial spin

spin  -> drift when norm(p) > 1
drift -> spin  when norm(p) < 1
