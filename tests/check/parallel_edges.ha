// Two edges join the same two behaviours: `a -> b` when x > 1 and, written later, `a -> b` when
// x > 2. Wherever the second holds the first does too, and fires first. A finding that names both
// must tell them apart: each is named with its place among the edges from `a` to `b` in the file.
//
// Expected: one `shadowed-edge` warning at the second edge, proved: "`a -> b (2nd)` never fires:
// wherever its guard holds, an earlier edge (`a -> b (1st)`) fires first"; a run's switches count
// `a -> b (1st)`.
automaton parallel_edges

var x: real = 0 in [-5, 5]

behaviour a { der x = 1 }
behaviour b { der x = 0 }

initial a

a -> b when x > 1
a -> b when x > 2
