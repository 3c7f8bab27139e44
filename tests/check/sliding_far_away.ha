// Chatters, but only outside the sampled ranges: `left` and `right` push into x = 0 from both
// sides, and `right` returns only where y > 200, outside y's sampled range [-100, 100] (y has
// no declared range). Inside the sampled ranges no sliding point exists; over y's whole line
// one does, so the proof fails there, and the witness search on the sample box widened tenfold
// at a time finds it. (`right` slows to 0 at x = 5, so x keeps its declared range.)
//
// Expected: `chattering` (witnessed at x = 0, y > 200, confirmed by a run); `right -> left`
// live (a witness with y > 200); `instantaneous-cycle` for left -> right -> left proved absent
// (right after `left -> right` fires x < 0, so `x > 0` cannot hold: the sign of x - 0 is
// exact); the `zeno` search is that of a chattering pair, reported as chattering.
automaton sliding_far_away

var x: real = 1 in [-5, 5]
var y: real = 0

behaviour left  { der x = -1 }
behaviour right { der x = 1 - x / 5 }

initial left

left  -> right when x < 0
right -> left  when x > 0 and y > 200
