//! Generated automata for the tests at scale (`scale.rs`) and the front end's bench
//! (`benches/frontend.rs`, which includes this file): one definition of each shape.

/// An automaton with `n` behaviours in a ring, `n` edges, and a definition and a guard per ten
/// behaviours: the shape of a large hand-written file.
pub fn generated(n: usize) -> String {
    let mut s = String::with_capacity(n * 120);
    s.push_str("// generated\nautomaton generated\n\nparam k = 1\nparam step = 0.5\n");
    s.push_str(
        "input p: vec2 from robot.reference\noutput u: vec2 to robot.reference_velocity = [0, 0]\n",
    );
    s.push_str("var x: real = 0 in [0, 1000]\n\n");
    for i in 0..n.div_ceil(10) {
        s.push_str(&format!("let d{i} = norm(p) * k + {i} * step\n"));
        s.push_str(&format!("guard g{i} = x > d{i} and dwell > 0.1\n"));
    }
    for i in 0..n {
        s.push_str(&format!(
            "behaviour b{i} {{ der x = k * (1 - x / ({i} + 1))  u = rotate(unit(p), {i} * 0.01) * step }}\n"
        ));
    }
    s.push_str("\ninitial b0\n\n");
    for i in 0..n {
        s.push_str(&format!(
            "b{i} -> b{} when g{} or x > {i} + 1 do x := 0\n",
            (i + 1) % n,
            i / 10
        ));
    }
    s
}

/// `let l0 = x + 1`, `let l1 = l0 + 1`, ...: `l{n-1}` is `x + n`, inlined through `n`
/// definitions. `der x = l{n-1} - n` is `der x = x`, so `x(t) = e^t` from `x = 1`.
pub fn let_chain(n: usize) -> String {
    let mut s = String::from("automaton chain\nvar x: real = 1\nlet l0 = x + 1\n");
    for i in 1..n {
        s.push_str(&format!("let l{i} = l{} + 1\n", i - 1));
    }
    s.push_str(&format!(
        "behaviour grow {{\n    der x = l{} - {n}\n}}\ninitial grow\n",
        n - 1
    ));
    s
}

/// Three chains of `n` named guards and definitions, each as deep as it is long, in the three
/// shapes the compiler lowers differently: a conjunction on the left (a guard's row of
/// branches), a disjunction on the right (a short circuit in a branch) and a negation. Each
/// comes to a single comparison; with `der x = 1` from 0 the run goes a → b at 0.02 s, b → c at
/// 0.03 s and c → d at 0.04 s.
pub fn guard_chains(n: usize) -> String {
    assert!(
        n % 2 == 1,
        "an odd number of negations keeps the sense of k0"
    );
    let mut s = String::from("automaton guards\nvar x: real = 0\n");
    s.push_str("guard g0 = x > 0.02\nguard h0 = x > 0.03\nlet k0 = x > 0.04\n");
    for i in 1..n {
        s.push_str(&format!(
            "guard g{i} = g{} and x > {}\n",
            i - 1,
            -(i as f64)
        ));
        s.push_str(&format!("guard h{i} = x > {} or h{}\n", 1000 + i, i - 1));
        s.push_str(&format!("let k{i} = not k{}\n", i - 1));
    }
    let last = n - 1;
    s.push_str(&format!(
        "behaviour a {{\n    der x = 1\n    invariant x < 0.025 or g{last}\n}}\n\
         behaviour b {{\n    der x = 1\n}}\nbehaviour c {{\n    der x = 1\n}}\n\
         behaviour d {{\n    der x = 1\n}}\ninitial a\n\
         a -> b when g{last}\nb -> c when h{last}\nc -> d when k{last}\n"
    ));
    s
}

/// The chain of guards that doubled the compiled code per level before shared names: `k{i}`
/// uses `k{i-1}` in both of its branches, and is `x > i` or so (`x >= i` for i ≥ 1). A closed
/// automaton: x flows at 1 from 0, so `a -> b when k{n}` fires at t = n, and stands still in
/// `b`. x's range, [0, 2n], holds the threshold at every length, so that the checker's searches
/// end alike at every length (a witness of `a -> b` in the sampled range), and the flows keep
/// it (`range-broken`).
pub fn doubling_chain(n: usize) -> String {
    let mut s = format!(
        "automaton chain\nvar x: real = 0 in [0, {}]\nguard k0 = x > 0\n",
        2 * n
    );
    for i in 1..=n {
        s.push_str(&format!(
            "guard k{i} = (x > {i} or k{p}) and not (x < {i} and k{p})\n",
            p = i - 1
        ));
    }
    s.push_str(&format!(
        "behaviour a {{ der x = 1 }}\nbehaviour b {{ der x = 0 }}\ninitial a\na -> b when k{n}\n"
    ));
    s
}

/// `n` levels of names each used twice in the next, in every shape the compiler shares: guards
/// through `and`, `or`, `not` and `if`, reals and vectors chosen by `if` (with comparisons of
/// values that may be NaN, `x / y`), fat comparisons and constants folded into them; with
/// `robot`, a boolean input among them. Every program reads the shared values.
pub fn shared_chains(n: usize, robot: bool) -> String {
    let mut s = String::from("automaton shared\nvar x: real = 0 in [-50, 50]\n");
    s.push_str("var y: real = 1 in [-50, 50]\nvar v: vec2 = [1, 0]\n");
    let sensed = if robot {
        s.push_str("input sensed: bool from sensor.detected\n");
        s.push_str("output velocity: vec2 to robot.reference_velocity = [0, 0]\n");
        "sensed and "
    } else {
        ""
    };
    s.push_str(&format!(
        "let r0 = x / y\nguard k0 = {sensed}r0 > 0\nlet m0 = if x > 0 then y else -y\n\
         let w0 = if k0 then v else -v\nguard j0 = y > x or {}\n",
        if robot { "not sensed" } else { "1 > 2" }
    ));
    for i in 1..=n {
        let p = i - 1;
        s.push_str(&format!(
            "guard k{i} = (x > {i} or k{p}) and not (x < {i} and k{p})\n\
             let m{i} = if m{p} > {i} then m{p} - 1 else m{p} + r0 * norm(w{p})\n\
             let w{i} = if k{p} or x == y within 0.5 then w{p} else rotate(w{p}, 0.1)\n\
             guard j{i} = if k{p} then j{p} else not j{p} and (1 < 2) or m{p} > w{p}.x\n"
        ));
    }
    s.push_str(&format!(
        "behaviour a {{\n    der x = 1\n    der y = m{n} / (1 + abs(m{n}))\n    der v = w{n} - v\n    \
         invariant x < 1000 or j{n}\n}}\n\
         behaviour b {{\n    der x = -1\n    der y = if k{n} then 1 else -1\n}}\ninitial a\n\
         a -> b when k{n} and norm(w{n}) > 0.5 or j{n} and (2 > 1)\n\
         b -> a when not k{n} or (1 > 2) or m{n} > 100 do y := m{n}\n"
    ));
    s
}

/// `doubling_chain(n)` and an edge back on the circle x² + y² = 3, which no sample hits
/// exactly and no proof can exclude: its searches stay open, and their work grows with their
/// budget (the boxes along the circle): at a billion boxes a proof runs for hours.
pub fn endless_chain(n: usize) -> String {
    format!(
        "{}var y: real = 0\nb -> a when x * x + y * y == 3\n",
        doubling_chain(n)
    )
}

/// The shapes of `benches/scaling.sh`: a ring of `n` behaviours, each moving `x` up and
/// stepping to the next at `x >= 1`.
pub fn ring(n: usize) -> String {
    let mut s = scaling_head("ring");
    for i in 0..n {
        s.push_str(&format!(
            "behaviour b{i} {{ der x = {}\n u = [0.05, 0] }}\n",
            1 + i % 3
        ));
    }
    s.push_str("initial b0\n");
    for i in 0..n {
        s.push_str(&format!("b{i} -> b{} when x >= 1 do x := 0\n", (i + 1) % n));
    }
    s
}

/// The bench's fan: `n` edges over a ring of 100 behaviours, each behaviour's `j`-th edge to
/// the next at `x >= 1 + j/(n/100)`: the first fires wherever the others hold.
pub fn fan(n: usize) -> String {
    let (m, k) = (100, n as f64 / 100.0);
    let mut s = scaling_head("fan");
    for i in 0..m {
        s.push_str(&format!(
            "behaviour b{i} {{ der x = {}\n u = [0.05, 0] }}\n",
            1 + i % 3
        ));
    }
    s.push_str("initial b0\n");
    for e in 0..n {
        let (i, j) = (e % m, e / m);
        s.push_str(&format!(
            "b{i} -> b{} when x >= {:.6} do x := 0\n",
            (i + 1) % m,
            1.0 + j as f64 / k
        ));
    }
    s
}

fn scaling_head(name: &str) -> String {
    format!(
        "automaton {name}\ninput p: vec2 from robot.reference\n\
         output u: vec2 to robot.reference_velocity = [0, 0]\nvar x: real = 0 in [0, 2]\n"
    )
}

/// `n` edges out of one behaviour, each live (the `i`-th fires for x in [2 − i/n, 2 − (i−1)/n))
/// and every two holding together at x = 2.
pub fn ladder(n: usize) -> String {
    let mut s = String::from(
        "automaton ladder\nvar x: real = 0 in [0, 2]\nbehaviour a { der x = 1 }\n\
         behaviour b { der x = 0 }\ninitial a\n",
    );
    for i in 1..=n {
        s.push_str(&format!(
            "a -> b when x >= {:.6}\n",
            2.0 - i as f64 / n as f64
        ));
    }
    s
}
