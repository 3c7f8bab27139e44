// unreachable-behaviour: no path of edges from `initial` leads to `island` or `shore`.
automaton islands

var x: real = 0
behaviour start { der x = 1 }
behaviour next { der x = -1 }
behaviour island { der x = 0 }
behaviour shore { der x = 2 }

initial start
start -> next when x > 1
next -> start when x < 0
island -> shore when x > 5
shore -> island when x < 5
