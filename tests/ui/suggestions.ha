// syntax: a misspelt keyword, and the operators of other languages, get a suggestion.
automaton habits

var x: real = 0
var y: real = 0

behavior still { der x = 0 }
behaviour go { der x = 1 }

initial go

go -> go wen x > 1
go -> go when x > 1 && y > 1
go -> go when x > 1 || y > 1
go -> go when !(x > 1)
let k = if x > 0 then 1 elif x < 0 then -1 else 0
