// Must flag `dead-edge` (x never exceeds 1) and `unreachable-behaviour` for `never`; the edge to
// `done` is live.
automaton dead_edge

var x: real = 0 in [0, 1]

behaviour run   { der x = 0.1 }
behaviour never { der x = 0 }
behaviour done  { der x = 0 }

initial run

run -> never when x > 2
run -> done  when x >= 1
