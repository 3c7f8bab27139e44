// Must not be Zeno: a timer guard keeps every round at least 1 s long (a certificate).
automaton timer

var x: real = 0

behaviour push { der x = 1 }
behaviour pull { der x = -1 }

initial push

push -> pull when dwell >= 1
pull -> push when dwell >= 1
