// A position without a declared range is sampled in [-10, 10] per axis (norm up to 14.2 m);
// `a -> b` needs norm(p) > 50. p moves at 1 m/s along x from the origin, so a run takes the
// edge at t = 50 s; a witness beyond the sample box shows it live. Over every finite p the
// norm itself overflows (|p| above f64::MAX, p = [1.35e308, 1.35e308]): a point where the guard
// traps, reported as such.
//
// Expected: no `dead-edge`, no `unreachable-behaviour`; `undefined-value` (witnessed, the
// norm infinite); every search decided.
automaton far_vec2

var p: vec2 = [0, 0]

behaviour a { der p = [1, 0] }
behaviour b { der p = [0, 0] }

initial a

a -> b when norm(p) > 50
