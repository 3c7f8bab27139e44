// A lag variable that must rise by 2 at rate 1 before the cycle can close: `rest -> work`
// sets lag := -1, `work` is left at once (`work -> cool` always holds), and `cool -> rest`
// needs lag >= 1, a travel of 2 from -1. No behaviour's own dwell is bounded (`cool` is
// entered with any lag the guards allow, `work` is left at once), but every behaviour raises
// the lag at a rate in [0.5, 1], so every round takes at least 2 / 1 = 2 s.
//
// Expected: no `zeno` finding; the cycle rest -> work -> cool -> rest has a non-Zeno
// certificate (proved, a clock: `lag` reset to -1 by `rest -> work`, the guard of
// `cool -> rest` false until it has moved 2, rate at most 1 per second: min_round_s 2). No
// `instantaneous-cycle` finding, proved by a stretch of three edges (no two consecutive guards
// exclude each other: it takes the three jumps in turn to see lag = -1 meet lag >= 1).
automaton lag

var lag: real = 0 in [-10, 10]
var y: real = 0 in [-5, 5]

behaviour rest { der lag = 0.5  der y = 1 }
behaviour work { der lag = 1    der y = -1 }
behaviour cool { der lag = 1    der y = -1 }

initial rest

rest -> work when y > 1 do lag := -1
work -> cool when true
cool -> rest when lag >= 1
