// A flow that leaves the declared range: x is declared in [0, 1] and `a` moves it at rate 1
// with no edge that holds at x = 1. Assuming the range, `a -> c when x > 2` could never hold;
// the run takes it at t = 2 s (x = 1 + 1·(t − 1) passes 2 at t = 2 s; `hexa run` ends in `c`,
// out-of-range event for x at t = 1 s).
//
// Expected: `range-broken` at the flow (witnessed: x = 1, rate 1); no `dead-edge`, no
// `unreachable-behaviour`.
automaton range_flow_out

var x: real = 0 in [0, 1]

behaviour a { der x = 1 }
behaviour c { der x = 0 }

initial a

a -> c when x > 2
