// Chatters, but only outside the sampled ranges: `left` and `right` push into x = 0 from both
// sides, and `right` returns only where y > 200, outside y's sampled range [-100, 100] (y has
// no declared range). Inside the sampled ranges no sliding point exists; over y's whole line
// one does, so the proof fails there and the result is no proof. (`right` slows to 0 at x = 5,
// so x keeps its declared range.)
//
// Expected: no `chattering` finding (the witnesses are sampled in [-100, 100]); the search
// `left` ⇄ `right` rests on the sampled ranges (y in [-100, 100]), and so does `dead-edge` for
// `right -> left`; `instantaneous-cycle` for left -> right -> left is proved absent (right
// after `left -> right` fires x < 0, so `x > 0` cannot hold: the sign of x - 0 is exact);
// `zeno` undecided.
automaton sliding_far_away

var x: real = 1 in [-5, 5]
var y: real = 0

behaviour left  { der x = -1 }
behaviour right { der x = 1 - x / 5 }

initial left

left  -> right when x < 0
right -> left  when x > 0 and y > 200
