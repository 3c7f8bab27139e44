// missing-initial: an automaton must say where it starts.
automaton nowhere

var x: real = 0
behaviour m { der x = 1 }
