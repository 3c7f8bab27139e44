// Must not chatter nor be Zeno: the flow crosses both switching surfaces transversally; the
// reset restarts the ramp, so every round takes at least 1 s.
automaton transversal

var x: real = 0 in [0, 3]

behaviour up   { der x = 1 }
behaviour more { der x = 1 }

initial up

up   -> more when x >= 1
more -> up   when x >= 2 do x := 0
