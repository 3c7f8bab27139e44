// A misspelt guard name: the unknown name suggests the guard, and the guard is not also
// reported unused.
automaton misspelt
var x: real = 0
guard arrived = x > 1
behaviour a { der x = 1 }
behaviour b { der x = 0 }
initial a
a -> b when arived
