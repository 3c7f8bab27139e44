// Must chatter: x' = -sign(x) as two behaviours, the classic Filippov sliding at x = 0.
automaton sign

var x: real = 1 in [-2, 2]

behaviour pos { der x = -1 }
behaviour neg { der x = 1 }

initial pos

pos -> neg when x < 0
neg -> pos when x > 0
