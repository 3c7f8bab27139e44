// allow_syntax: an `allow CODE` stands before an edge, not before another item.
automaton allowing

var x: real = 0 in [-5, 5]

behaviour a { der x = 1 }

initial a

allow overlapping-edges
behaviour b { der x = -1 }
