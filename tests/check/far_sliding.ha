// Chatters only far outside the sample box: `left` and `right` push into x = 0 from both
// sides, and `right` returns only where z < -500 (z has no declared range and does not move).
// A proof that no sliding point exists holds inside z's sample box [-100, 100] and fails over
// every finite z; the witness search widened tenfold at a time finds a sliding point with
// z < -500, and a run started there confirms it (n·f_left = -1, n·f_right = 1 on x = 0).
// (`right` slows to 0 at x = 5.)
//
// Expected: `chattering` (witnessed, z < -500, confirmed by a run); every search decided.
automaton far_sliding

var x: real = 1
var z: real = -1000

behaviour left  { der x = -1  der z = 0 }
behaviour right { der x = 1 - x / 5  der z = 0 }

initial left

left  -> right when x < 0
right -> left  when x > 0 and z < -500
