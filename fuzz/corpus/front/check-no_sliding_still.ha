// Must not chatter, proved by the directions: `push` moves x up into `push -> hold`, and `hold`
// does not move x at all (no `der x`), so the comparison x >= 0 moves one way only and a run
// cannot switch on it back and forth. `hold` returns when its timer runs out.
//
// Expected: no `chattering`; the search `push` ⇄ `hold` proved, with a `no-sliding`
// certificate; a `zeno` non-Zeno certificate (the timer: every round takes at least 0.5 s).
automaton no_sliding_still

var x: real = -1 in [-5, 5]

behaviour push { der x = 1 }
behaviour hold { }

initial push

push -> hold when x >= 0
hold -> push when dwell >= 0.5 do x := -1
