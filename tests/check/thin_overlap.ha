// Two edges that hold together only on a thin set: p within a tenth of a millimetre of the
// circle of 0.2 m about q, with p - q in the quadrant where both components are above 0.1 m,
// and p itself east of x = 5 km (so p is read apart from q - p: no translation helps). Random
// samples, clustered ones included, miss the band; the checker's repair moves a sample onto
// the first guard's band and then into the quadrant and east.
//
// Expected: `overlapping-edges` (warning) for `a -> b` and `a -> c` in `a`, witnessed, with
// norm(p - q) within 0.0001 of 0.2 and p.x above 5000; every search decided.
automaton thin_overlap

input p: vec2 from robot.reference in [-1e4, 1e4]
input q: vec2 from scenario.goal in [-1e4, 1e4]

output velocity: vec2 to robot.reference_velocity = [0, 0]

let d = p - q

behaviour a { }
behaviour b { }
behaviour c { }

initial a

a -> b when norm(d) == 0.2 within 0.0001
a -> c when dot(d, [1, 0]) > 0.1 and dot(d, [0, 1]) > 0.1 and dot(p, [1, 0]) > 5000
