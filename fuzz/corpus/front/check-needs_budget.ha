// Decided only with more effort: x(1 - x) + y(1 - y) is at most 0.5 (at x = y = 0.5), so the
// edge to `b` can never fire; naive interval evaluation overestimates the sum on a box, and
// the proof needs boxes about 0.03 wide around the maximum.
//
// Expected at the default budget (1000 boxes per stage): no finding; one search left open,
// `dead-edge` for `a -> b`, undecided within the budget (the account line says so, and
// `--deny undecided` makes it an error).
// Expected with `--budget 16000`, or a time budget that reaches it (rounds of 1000, 4000,
// 16000): `dead-edge` for `a -> b` (proved) and `unreachable-behaviour` for `b` (proved, its
// certificate the cut `a -> b`); every search decided.
automaton needs_budget

var x: real = 0.2 in [0, 1]
var y: real = 0.2 in [0, 1]

behaviour a { der x = 0  der y = 0 }
behaviour b { der x = 0  der y = 0 }

initial a

a -> b when x * (1 - x) + y * (1 - y) > 0.5 + 1e-3
