// Not decided: `spin` turns the state round the origin, tangent to the circle |p| = 1 that
// `spin -> drift` switches on, and `drift` moves straight out. A comparison of |p| moved by a
// flow tangent to its surface has a rate enclosure around 0 on every box, so first-order
// interval evaluation proves nothing there; no sliding point is found either (none exists:
// `drift` never comes back inside).
//
// Expected: no `chattering` finding; the search `spin` ⇄ `drift` undecided within the budget
// (`--deny undecided` makes it an error).
automaton tangent

var p: vec2 = [1, 0] in [-2, 2] [-2, 2]

behaviour spin  { der p = rotate(p, pi / 2) }
behaviour drift { der p = p }

initial spin

spin  -> drift when norm(p) > 1
drift -> spin  when norm(p) < 1
