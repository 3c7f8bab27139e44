// Must not flag `undefined-value`: `if` evaluates only the branch it picks, and ln(x) and 1/x
// are taken only where x > 0.001 (proved by splitting the box where the condition is undecided).
automaton if_guarded

var x: real = 1 in [-1, 1]
var y: real = 0 in [-100, 100]

behaviour a {
    der x = -1
    der y = if x > 0.001 then ln(x) + 1 / x else 0
}
behaviour b { der x = 0 }

initial a

a -> b when x <= -0.5
