// A range the file keeps: x in [0, 1] rises in `up` until `up -> down` fires at x >= 1, and
// falls in `down` until `down -> up` at x <= 0; the reset of n is a `min` that stays in
// [0, 5]. At x = 1 the flow of `up` points out, but an edge holds there, so the run jumps
// instead. The dead edge is proved, resting on ranges the file keeps (`hexa run`: x stays in
// [0, 1], n reaches 5 at t = 9 s and stays, `far` is never entered).
//
// Expected: no `range-broken` (both ranges proved kept); `dead-edge` for `up -> far` (proved)
// and `unreachable-behaviour` for `far`.
automaton range_kept

var x: real = 0 in [0, 1]
var n: real = 0 in [0, 5]

behaviour up   { der x = 1 }
behaviour down { der x = -1 }
behaviour far  { der x = 0 }

initial up

up -> down when x >= 1 do n := min(n + 1, 5)
down -> up when x <= 0
up -> far when x > 2 or n > 5
