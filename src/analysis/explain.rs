//! `hexa check --explain CODE`: what each analysis code means, how it is decided, and a small
//! example that is flagged.

/// The text for a code of LANGUAGE.md's table that the analysis reports, or `None`.
pub fn explain(code: &str) -> Option<&'static str> {
    Some(match code {
        "unreachable-behaviour" => {
            "unreachable-behaviour: no run from `initial` can reach this behaviour.

The analysis removes every edge proved dead or shadowed and searches the rest of the graph from
`initial`. A behaviour left out is unreachable (proved). Behaviours with no path at all are
reported by the front end.

    var x: real = 0 in [0, 1]
    behaviour a { der x = 1 }
    behaviour b { der x = 0 }
    initial a
    a -> b when x > 2      // dead: x never exceeds 1, so `b` is unreachable"
        }
        "dead-edge" => {
            "dead-edge: this edge's guard can never hold where it is tried.

Proved by interval evaluation of the guard over the source's domain, bisecting the box where one
interval is too coarse. The domain is every value a run can take: the declared ranges
(`in [lo, hi]`), every finite number for a variable or input declared without one, `t` and
`dwell` every time from 0, booleans both values, and the source's invariant. Witnesses are
sampled from the declared ranges or, where there is none, from defaults (positions in
[-10, 10] m per axis, the heading in [-pi, pi], other reals in [-100, 100], `t` and `dwell` in
[0, 60] s). A guard that cannot hold there but is not proved for every value is no finding:
`--explain dead-edge FILE` lists it as resting on the sampled ranges; declare the ranges to
decide it.

    var x: real = 0 in [0, 1]
    a -> b when x > 2"
        }
        "shadowed-edge" => {
            "shadowed-edge: an earlier edge from the same behaviour always fires first.

Edges are tried in file order; this edge's guard is proved to imply an earlier one's in the
source's domain (every value a run can take, as for `dead-edge`), so it never fires.

    a -> b when x > 0
    a -> c when x > 1      // whenever x > 1, x > 0 fired first"
        }
        "overlapping-edges" => {
            "overlapping-edges: two edges from one behaviour can hold at once; file order decides.

The witness is a point of the source's domain where both guards hold (checked with the exact
machine). Not an error: say so in the file, or make the guards exclusive. An earlier `any`
edge is a priority by construction; its overlaps are listed by `--explain overlapping-edges
FILE` instead of warned about.

    a -> b when x > 0
    a -> c when x < 1      // at x = 0.5 both hold; `a -> b` fires"
        }
        "thin-fat-guard" => {
            "thin-fat-guard: a `within` band that one step can jump over at the speeds the flows allow.

`A == B within D` holds on a band 2D wide. If the flow changes A - B by R per second, one step
of dt moves it R*dt: with R*dt >= 2D a run can step over the band and never see the guard.
Proved safe by an interval bound on R (dual numbers over intervals); flagged with a witness
point on the band's edge.

    var x: real = 0
    behaviour a { der x = 10 }
    a -> b when x == 1 within 0.01   // 10 m/s * 0.01 s = 0.1 > 0.02"
        }
        "instantaneous-cycle" => {
            "instantaneous-cycle: a cycle of edges that can all fire at one instant.

The executor would jump around the cycle until `max_jumps` and stop with an error. Proved
absent when two consecutive guards cannot hold at one instant (resets applied); flagged with a
witness replayed for 64 jumps and confirmed by a run.

    a -> b when x >= 0
    b -> a when x >= 0"
        }
        "chattering" => {
            "chattering: two behaviours switch on one surface with both flows pushing into it.

At a point of the switching surface s = 0 (for `f < g`, s = f - g; for a fat guard both band
edges), the first behaviour's flow has n.f_A pushing into the second's guard, and the second's
flow n.f_B pushes back into the first's: Filippov sliding. A run switches at every step (or at
every located event). The witness gives the state, the inputs and both normal components; the
executor, started there, confirms it with its chattering detector (\"confirmed: N switches in
T s\"). Fix: a sliding behaviour on the surface, or hysteresis.

    var x: real = 1
    behaviour pos { der x = -1 }
    behaviour neg { der x = 1 }
    pos -> neg when x < 0
    neg -> pos when x > 0   // x' = -sign(x): sliding at x = 0"
        }
        "zeno" => {
            "zeno: switching times that can accumulate.

Three results, per cycle of the graph of live edges:
- instantaneous cycles (reported as `instantaneous-cycle`);
- cycles whose runs switch at geometrically shrinking intervals (the bouncing ball, the two
  water tanks): a run of the executor with its Zeno detector gives the estimated accumulation
  time and the state near it;
- a non-Zeno certificate for cycles with a positive minimum dwell: a timer guard (`dwell >= T`
  proved false below some T), or a hysteresis gap divided by the fastest rate of the guard's
  quantity (interval dual numbers). With a file, `--explain zeno FILE` lists the certificates.

    behaviour fall { der h = v  der v = -g  invariant h >= 0 }
    fall -> fall when h <= 0 and v < 0 do v := -e * v"
        }
        "undefined-value" => {
            "undefined-value: an expression that can be NaN or infinite where it is used.

Each program is searched over the domain where the executor runs it: outputs and flows over the
behaviour's flow domain (no outgoing guard holds), guards over its ranges and invariant, resets
where their edge fires, each over every value a run can take (as for `dead-edge`). Proved
defined by interval evaluation; flagged with a point where the compiled code traps (0/0, x/0,
ln or sqrt of a negative), sampled from the declared or default ranges. Without declared
ranges a sum or product of variables may overflow for huge values, and the proof then rests
on the sampled ranges (`--explain undefined-value FILE` says so).

    let u = (goal - p) / norm(goal - p)   // 0/0 at p = goal unless an edge leaves first"
        }
        _ => return None,
    })
}

/// Every code `explain` knows.
pub const CODES: [&str; 9] = [
    "unreachable-behaviour",
    "dead-edge",
    "shadowed-edge",
    "overlapping-edges",
    "thin-fat-guard",
    "instantaneous-cycle",
    "chattering",
    "zeno",
    "undefined-value",
];

#[cfg(test)]
mod tests {
    #[test]
    fn every_code_has_a_text_with_an_example() {
        for c in super::CODES {
            let t = super::explain(c).unwrap();
            assert!(t.starts_with(c), "{c}");
            assert!(t.contains("    "), "{c} has no example");
        }
        assert!(super::explain("no-such-code").is_none());
    }
}
