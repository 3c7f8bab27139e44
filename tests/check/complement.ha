// Two edges of one behaviour whose guards test the same values with complementary comparisons,
// at a comparison's boundary: `abs(h) < 0.5` against `not (abs(h) < 0.5)`, `x * y > 0` against
// `x * y <= 0`. Intervals alone cannot tell them apart where a box holds the boundary (both are
// undecided on any box that contains abs(h) = 0.5 or x * y = 0); what the first guard's
// comparisons said about the same values can: a strict order between two floats leaves a
// float's step between them.
//
// Expected: no `overlapping-edges`, both overlap searches proved (each pair cannot hold
// together); no `dead-edge`. (The flows decay toward 0, so the variables keep their ranges.)
automaton complement

var x: real = 0 in [-1, 1]
var y: real = 0 in [-1, 1]
var h: real = 0 in [-1, 1]

guard chosen = abs(h) < 0.5

behaviour roam   { der x = -x  der y = -y  der h = -h }
behaviour wander { der x = -x  der y = -y }
behaviour one    { }
behaviour two    { }

initial roam

roam   -> one    when y > 0 and chosen and x > 0
roam   -> two    when y > 0 and not chosen
roam   -> wander when y < -0.5
wander -> one    when x * y > 0
wander -> two    when x * y <= 0
