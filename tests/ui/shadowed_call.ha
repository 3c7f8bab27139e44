// shadowed-builtin: a declaration hides the built-in everywhere in its file; calling it is a
// `type` error that names the declaration.
automaton hidden

param limit = 0.3
var x: vec2 = [0, 0]

behaviour go { der x = limit(x, limit) }

initial go
