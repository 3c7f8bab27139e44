// Must flag `dead-edge` for `run -> never` and `unreachable-behaviour` for `never`: the `if` is
// max(x, 1 − x), never below 0.5 (proved by splitting where the condition is undecided, where
// the value is the hull of both branches). The edge to `done` is live.
automaton if_dead_edge

var x: real = 0 in [0, 1]

behaviour run   { der x = 0.1 }
behaviour never { der x = 0 }
behaviour done  { der x = 0 }

initial run

run -> never when (if x > 0.5 then x else 1 - x) < 0.4
run -> done  when x >= 1
