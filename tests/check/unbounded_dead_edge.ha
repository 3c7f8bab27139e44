// Must flag `dead-edge` for `a -> never`, `shadowed-edge` for `a -> late` (then both
// `unreachable-behaviour`), proved for every value of x and y: neither has a declared range.
// The timer edge `a -> timer` is live (t has no upper bound; a witness at t > 100, beyond t's
// sample box of 60 s), and holds together with `a -> first` and `a -> late` there
// (`overlapping-edges`, witnessed). `x * x` overflows for |x| > 1.3e154: the guard of
// `a -> never` traps there (`undefined-value`, witnessed).
automaton unbounded_dead_edge

var x: real = 0
var y: real = 0

behaviour a {
    der x = 1
    der y = x
}
behaviour never { der x = 0 }
behaviour first { der x = 0 }
behaviour late  { der x = 0 }
behaviour timer { der x = 0 }

initial a

a -> never when x * x < -1 or (x > 1 and x < 0)
a -> first when y > 0
a -> late  when y > 5 and x > 3
a -> timer when t > 100
