// A vec2 has two components: `[1, 2, 3]` says so.
automaton three
var p: vec2 = [1, 2, 3]
behaviour b { der p = [0, 0] }
initial b
