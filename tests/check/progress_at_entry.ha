// A cycle whose second edge needs progress since its behaviour was entered, as navigation.ha's
// `follow_* -> goal_attraction` does: `norm(p) < entry(norm(p))` cannot hold at the instant of
// entry, where the entry value is the value itself. The reset of `n` on the way does not touch
// what `p` is: what the first guard said of p stays known after the jump.
//
// Expected: no `instantaneous-cycle`: the search for a -> b -> a is proved (a round takes time:
// right after `a -> b` fires, the guard of `b -> a` cannot hold). No `zeno` finding, but the
// search stays undecided: a round can be as short as one likes (`b` is left as soon as p has
// moved at all), so there is no certificate, and the executor's runs switch once per step.
automaton progress_at_entry

var p: real = 3 in [-10, 10]
var n: real = 0 in [0, 100]

behaviour a { der p = -1  der n = 0 }
behaviour b { der p = -1  der n = 1 }

initial a

a -> b when p > 1 do n := 0
b -> a when abs(p) < entry(abs(p)) and n >= 0
