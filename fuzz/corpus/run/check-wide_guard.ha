// Must not flag `thin-fat-guard`: the band |x - 5| < 0.5 is 1 wide, a step moves x by 0.1.
automaton wide_guard

var x: real = 0 in [0, 20]

behaviour fast { der x = 10 }
behaviour stop { der x = 0 }

initial fast

fast -> stop when x == 5 within 0.5
