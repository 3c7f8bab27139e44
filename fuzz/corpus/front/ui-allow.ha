// allow: `allow CODE` before an edge states that a finding is intended; only
// `overlapping-edges` can be, each once, and the code must exist.
automaton allowing

var x: real = 0 in [-5, 5]

behaviour a { der x = 1 }
behaviour b { der x = -1 }

initial a

allow overlapping-edges
a -> b when x > 0
allow overlaping-edges
a -> b when x > 1
allow dead-edge
b -> a when x < -1
allow overlapping-edges allow overlapping-edges
b -> a when x < -2
