// Must not chatter, proved over every value a run can take: x has no declared range, and the
// surfaces x = 1 (`on` leaves) and x = -1 (`off` leaves) are 2 apart; the proof covers the
// whole line, not only the sampled range [-100, 100].
//
// Expected: no `chattering`; the search `on` ⇄ `off` proved (not "rests on the sampled
// ranges"), with a `no-sliding` certificate; a `zeno` non-Zeno certificate (hysteresis).
automaton no_sliding_unbounded

var x: real = 0

behaviour on  { der x = 1 }
behaviour off { der x = -1 }

initial on

on  -> off when x >= 1
off -> on  when x <= -1
