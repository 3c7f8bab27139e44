// Must flag `thin-fat-guard`: the band |x - 5| < 0.01 is 0.02 wide and x moves 10 per second,
// 0.1 per step of 0.01 s.
automaton thin_guard

var x: real = 0 in [0, 20]

behaviour fast { der x = 10 }
behaviour stop { der x = 0 }

initial fast

fast -> stop when x == 5 within 0.01
