//! The built-in operations mean one thing in every phase (`hexa_core::ops`): every program compiled
//! from `automata/`, `tests/check/` and random automata computes the same values in the machine
//! (`ir::vm`), the checker's `f64` interpreter and the values of its dual numbers; the interval
//! interpreter encloses them at random points of a box; and a constant expression has, in `sema`,
//! the value the machine computes for it at run time (or is undefined where the machine traps).

use hexa_check::space::Rng;
use hexa_core::interp::{self, Dual, Hooks, Plain};
use hexa_core::interval::{Interval, Tri};
use hexa_core::ir::vm::{self, Cmp, Op};
use hexa_core::ir::{compile, Code, CompileOptions, Compiled};
use hexa_core::ops::{Class, Comparison, Form, Operand, Relation, Test};
use hexa_core::sema::model::{Model, Value};
use proptest::prelude::*;
use std::collections::{HashMap, HashSet};

/// Every program of a compiled automaton, named for messages.
fn programs(c: &Compiled) -> Vec<(String, &Code)> {
    let mut out = Vec::new();
    for (i, b) in c.behaviours.iter().enumerate() {
        out.push((format!("behaviour {i} step"), &b.step));
        out.push((format!("behaviour {i} guards"), &b.guards));
        out.push((format!("behaviour {i} flows"), &b.flows));
        out.push((format!("behaviour {i} invariant"), &b.invariant));
    }
    for (i, e) in c.edges.iter().enumerate() {
        out.push((format!("edge {i} guard"), &e.guard));
        out.push((format!("edge {i} resets"), &e.resets));
    }
    out.push(("var_init".into(), &c.var_init));
    out.push(("initial_resets".into(), &c.initial_resets));
    out.push(("entry_capture".into(), &c.entry_capture));
    out
}

/// A state value: mostly moderate, sometimes an edge of `f64` or of a function's domain.
fn sample(rng: &mut Rng) -> f64 {
    const SPECIAL: [f64; 12] = [
        0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 3.0, 1e-300, -1e300, 5e-324, 1e20, -7.5,
    ];
    let sign = if rng.next_u64().is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    match rng.next_u64() % 10 {
        0 | 1 => SPECIAL[(rng.next_u64() % SPECIAL.len() as u64) as usize],
        2 => sign * 10f64.powf(rng.unit() * 40.0 - 20.0),
        3 => (rng.next_u64() % 7) as f64 - 3.0,
        _ => rng.unit() * 20.0 - 10.0,
    }
}

/// Equal as the machine holds them: the same bits, or both NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn encloses(i: Interval, x: f64) -> bool {
    if x.is_nan() {
        i.nan
    } else {
        i.lo <= x && x <= i.hi
    }
}

/// Records the decisions and the possible traps of an interval run, and goes on past them.
#[derive(Default)]
struct Record {
    decided: HashMap<usize, Tri>,
    trapped: HashSet<usize>,
}

impl Hooks<Interval> for Record {
    fn decide(&mut self, pc: usize, test: Test, s: Interval, _: f64) -> Tri {
        let t = test.on_interval(s);
        self.decided.insert(pc, t);
        t
    }
    fn trap(&mut self, pc: usize, _: u32) -> bool {
        self.trapped.insert(pc);
        true
    }
}

/// Dual numbers over `f64`, deciding by the value as the machine does.
struct Exact;

impl Hooks<Dual<f64>> for Exact {
    fn decide(&mut self, _: usize, test: Test, s: Dual<f64>, _: f64) -> Tri {
        Tri::from_bool(test.holds(s.v))
    }
}

/// The truth of comparison `op` on the frame `f` as the machine computes it (`Cmp::eval`,
/// `within`, not the surface functions the interpreters decide by); `None` where it traps.
fn point_truth(op: &Op, f: &[f64]) -> Option<bool> {
    let c = op.comparison().expect("a comparison");
    let r = |o: Operand| o.value(|s| f[s as usize]);
    let x = f[c.a as usize];
    match c.relation {
        Relation::Order(cmp, tol) => cmp.eval(x, r(c.b), tol),
        Relation::Within(w) => hexa_core::ops::within(x, r(c.b), r(w)),
    }
}

/// How many ops of `code` load and compute before the first comparison, jump or check: the
/// compiler puts all arithmetic there (and the deferred logic of shared names), so every later
/// op reads values computed by then.
fn prefix(code: &Code) -> usize {
    code.ops()
        .iter()
        .position(|op| !(op.is_total() || op.class() == Class::Load))
        .unwrap_or(code.ops().len())
}

/// Runs `code` on `f` as the machine does, op by op: the indices of the ops it ran, to the end
/// or to the op that trapped.
fn executed(code: &Code, f: &mut [f64]) -> Vec<usize> {
    let mut ran = Vec::new();
    let mut pc = 0;
    while pc < code.ops().len() {
        ran.push(pc);
        if code.ops()[pc].exec(f, &mut pc).is_err() {
            break;
        }
    }
    ran
}

/// Runs `code` at `points` random states (and boxes around them) in every domain and checks
/// that they agree; `Err` says where they do not.
fn agree(
    c: &Compiled,
    name: &str,
    code: &Code,
    rng: &mut Rng,
    points: usize,
) -> Result<(), String> {
    let n = c.layout.state_len as usize;
    let base = c.frame();
    let pre = prefix(code);
    // The slots written behind the jumps.
    let late: HashSet<u32> = code.ops()[pre..]
        .iter()
        .filter_map(|op| op.writes())
        .flat_map(|(d, w)| d..d + w as u32)
        .collect();
    for _ in 0..points {
        // A box around a random state, and points in it (the centre, corners, inside).
        let centre: Vec<f64> = (0..n).map(|_| sample(rng)).collect();
        let boxed: Vec<Interval> = centre
            .iter()
            .map(|&p| {
                let scale = p.abs().max(1.0);
                let w = [0.0, 1e-9, 1e-2, 1.0][(rng.next_u64() % 4) as usize] * scale;
                Interval::new(p - w, p + w)
            })
            .collect();
        let mut fi: Vec<Interval> = base.iter().map(|&x| Interval::point(x)).collect();
        fi[..n].copy_from_slice(&boxed);
        let mut record = Record::default();
        let _ = interp::run(code.ops(), &mut fi, &mut record);
        let mut fi_pre: Vec<Interval> = base.iter().map(|&x| Interval::point(x)).collect();
        fi_pre[..n].copy_from_slice(&boxed);
        let _ = interp::run(&code.ops()[..pre], &mut fi_pre, &mut Record::default());
        for k in 0..4 {
            let q: Vec<f64> = boxed
                .iter()
                .zip(&centre)
                .map(|(b, &p)| match k {
                    0 => p,
                    1 => b.lo,
                    2 => b.hi,
                    _ => (b.lo + rng.unit() * (b.hi - b.lo)).clamp(b.lo, b.hi),
                })
                .collect();
            let at = || format!("{name} at {q:?}");
            let mut fv = base.clone();
            fv[..n].copy_from_slice(&q);
            let mut ff = fv.clone();
            let mut fd: Vec<Dual<f64>> = fv.iter().map(|&x| Dual::new(x, 0.0)).collect();
            if n > 0 {
                fd[0].d = 1.0;
            }
            let mut fp = fv.clone();
            let fv_start = fv.clone();
            // The machine, the f64 interpreter and the values of the dual numbers.
            let rv = code.run(&mut fv).err().map(|t| t.site);
            let rf = interp::run(code.ops(), &mut ff, &mut Plain)
                .err()
                .map(|s| s.site);
            let rd = interp::run(code.ops(), &mut fd, &mut Exact)
                .err()
                .map(|s| s.site);
            if rv != rf || rv != rd {
                return Err(format!(
                    "{}: traps {rv:?} (vm), {rf:?} (f64), {rd:?} (dual)",
                    at()
                ));
            }
            for s in 0..fv.len() {
                if !same(fv[s], ff[s]) || !same(fv[s], fd[s].v) {
                    return Err(format!(
                        "{}: slot {s} is {} (vm), {} (f64), {} (dual)",
                        at(),
                        fv[s],
                        ff[s],
                        fd[s].v
                    ));
                }
            }
            // Intervals enclose every value the arithmetic computes.
            vm::run(&code.ops()[..pre], &mut fp).expect("arithmetic does not trap");
            for op in &code.ops()[..pre] {
                let Some((d, w)) = op.writes() else { continue };
                for s in d as usize..d as usize + w as usize {
                    if !encloses(fi_pre[s], fp[s]) {
                        return Err(format!(
                            "{}: {op:?} gives {} outside {:?}",
                            at(),
                            fp[s],
                            fi_pre[s]
                        ));
                    }
                }
            }
            // Intervals enclose every value computed behind the jumps that the machine computed:
            // an `if`'s choice, and the arithmetic on it. (The interval run takes every path
            // the machine takes, and these slots are written once.)
            let mut fs = fv_start.clone();
            let ran = executed(code, &mut fs);
            for &pc in &ran {
                let op = &code.ops()[pc];
                let chosen = matches!(op, Op::Select(..) | Op::Select2(..));
                if pc < pre || !(chosen || op.is_total()) {
                    continue;
                }
                let Some((d, w)) = op.writes() else { continue };
                for s in d as usize..d as usize + w as usize {
                    if !encloses(fi[s], fs[s]) {
                        return Err(format!(
                            "{}: {op:?} gives {} outside {:?}",
                            at(),
                            fs[s],
                            fi[s]
                        ));
                    }
                }
            }
            // A comparison the intervals decide holds or fails at every point; one that traps
            // at a point may trap over the box.
            // Its operands: as the prefix computed them for one in it (a deferred comparison,
            // which reads the state before the program writes it), as the machine computed
            // them where it ran it, else as the arithmetic before the jumps did (unless one is
            // computed behind them).
            for (pc, op) in code.ops().iter().enumerate() {
                if !op.is_comparison() {
                    continue;
                }
                let frame = if pc < pre {
                    &fp
                } else if ran.contains(&pc) {
                    &fs
                } else if op.reads().iter().any(|(s, _)| late.contains(&s)) {
                    continue;
                } else {
                    &fp
                };
                // A deferred comparison records its trap in its trap slot instead.
                let flagged = |pc: usize| match op.comparison() {
                    Some(Comparison {
                        form: Form::Deferred(d),
                        site,
                        ..
                    }) => encloses(fi[d as usize + 1], hexa_core::ops::trap_code(site)),
                    _ => record.trapped.contains(&pc),
                };
                match (point_truth(op, frame), record.decided.get(&pc)) {
                    (None, _) if record.decided.contains_key(&pc) && !flagged(pc) => {
                        return Err(format!("{}: {op:?} traps, unflagged over the box", at()))
                    }
                    (Some(t), Some(&d)) if d != Tri::Unknown && d != Tri::from_bool(t) => {
                        return Err(format!("{}: {op:?} is {t} but decided {d:?}", at()))
                    }
                    _ => {}
                }
            }
            if let Some(site) = rv {
                let flagged = code
                    .ops()
                    .iter()
                    .enumerate()
                    .any(|(pc, op)| op.site() == Some(site) && record.trapped.contains(&pc));
                if !flagged {
                    return Err(format!(
                        "{}: traps at site {site}, unflagged over the box",
                        at()
                    ));
                }
            }
        }
    }
    Ok(())
}

fn agree_everywhere(src: &str, what: &str, points: usize, seed: u64) -> Result<usize, String> {
    let loaded = hexa::load(src, &[]);
    // Every file given is well-formed: one that is not would be skipped unseen.
    let Some(model) = loaded.model else {
        return Err(format!("{what}: no model: {:#?}", loaded.diagnostics));
    };
    let c = compile(&model, CompileOptions::default());
    // Initial values are constants: sema's value is the one the machine starts from.
    let params: Vec<Option<Value>> = model.params.iter().map(|p| Some(p.value)).collect();
    let mut start = c.frame();
    if c.var_init.run(&mut start).is_ok() {
        for (v, &slot) in model.vars.iter().zip(&c.layout.var) {
            let konst = hexa_core::sema::eval::eval_const(&v.init, &params);
            let (k, n) = konst.map_or(([f64::NAN; 2], 0), |k| k.slots());
            let at = &start[slot as usize..slot as usize + n];
            if n == 0 || !k[..n].iter().zip(at).all(|(a, b)| same(*a, *b)) {
                return Err(format!(
                    "{what}: `{}` starts at {at:?}, sema says {konst:?}",
                    v.name
                ));
            }
        }
    }
    let mut rng = Rng::new(seed);
    let progs = programs(&c);
    for (name, code) in &progs {
        agree(&c, &format!("{what}: {name}"), code, &mut rng, points)?;
    }
    Ok(progs.len())
}

fn files(dir: &str) -> Vec<(String, String)> {
    let dir = format!("{}/{dir}", root!());
    let mut out: Vec<(String, String)> = std::fs::read_dir(crate::at(&dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ha"))
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(crate::at(&p)).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// The automata, the finding demos and the checker's corpus.
fn corpus() -> Vec<(String, String)> {
    ["automata", "examples/findings", "tests/check"]
        .into_iter()
        .flat_map(files)
        .collect()
}

#[test]
fn ops_every_program_of_the_automata_and_the_corpus_agrees_in_every_domain() {
    let mut checked = 0;
    for (path, src) in corpus() {
        checked += agree_everywhere(&src, &path, 12, 7).unwrap_or_else(|e| panic!("{e}"));
    }
    assert!(checked > 100, "only {checked} programs");
}

/// `ir::fuse`'s invariant: each behaviour's fused step program gives what the plain one gives,
/// bit for bit (the edge that fired and, when none did, the outputs and flows), or traps at the
/// same site, at `points` random states. Returns how many
/// runs had a superinstruction or an immediate-operand branch in them.
fn fused_agrees(src: &str, what: &str, points: usize, seed: u64) -> Result<usize, String> {
    let loaded = hexa::load(src, &[]);
    let Some(model) = loaded.model else {
        return Err(format!("{what}: no model: {:#?}", loaded.diagnostics));
    };
    let fused = compile(&model, CompileOptions::default());
    let plain = compile(
        &model,
        CompileOptions {
            fuse: false,
            ..CompileOptions::default()
        },
    );
    let mut rng = Rng::new(seed);
    let mut seen = 0;
    let n = fused.layout.state_len as usize;
    for (i, (f, p)) in fused.behaviours.iter().zip(&plain.behaviours).enumerate() {
        let special = f.step.ops().len() < p.step.ops().len()
            || f.step
                .ops()
                .iter()
                .any(|op| matches!(op, Op::BranchK(..) | Op::BranchWithinK(..)));
        for _ in 0..points {
            let mut a = fused.frame();
            for x in &mut a[..n] {
                *x = sample(&mut rng);
            }
            let mut b = a.clone();
            let (ra, rb) = (f.step.run_loaded(&mut a), p.step.run_loaded(&mut b));
            if ra != rb {
                return Err(format!("{what}: behaviour {i}: fused {ra:?}, plain {rb:?}"));
            }
            if ra.is_err() {
                continue;
            }
            // What the executor reads: the edge that fired, and, when none did, the outputs
            // and the flows (temporaries only the plain code needed may be left unwritten).
            let mut read: Vec<usize> = vec![f.fired as usize];
            if a[f.fired as usize] < 0.0 {
                for o in f.step_outputs.iter().chain(f.step_ders.iter().flatten()) {
                    read.extend(o.slot as usize..o.slot as usize + o.width as usize);
                }
            }
            if let Some(&k) = read.iter().find(|&&k| !same(a[k], b[k])) {
                return Err(format!(
                    "{what}: behaviour {i}: slot {k} is {} fused, {} plain\n{:?}",
                    a[k],
                    b[k],
                    f.step.ops()
                ));
            }
            seen += usize::from(special);
        }
    }
    Ok(seen)
}

#[test]
fn ops_fused_step_programs_compute_what_the_plain_ones_do() {
    let mut seen = 0;
    for (path, src) in corpus() {
        seen += fused_agrees(&src, &path, 40, 11).unwrap_or_else(|e| panic!("{e}"));
    }
    // The navigation automata fuse every superinstruction of the table.
    let src =
        std::fs::read_to_string(crate::at(format!("{}/automata/navigation.ha", root!()))).unwrap();
    let model = hexa::load(&src, &[]).model.unwrap();
    let c = compile(&model, CompileOptions::default());
    let kinds: HashSet<String> = c
        .behaviours
        .iter()
        .flat_map(|b| b.step.ops().iter())
        .map(|op| format!("{:?}", op.kind()))
        .collect();
    for k in [
        "SubNorm",
        "DivScale2",
        "MulAdd",
        "MulMul",
        "SubMul",
        "DivNeg",
        "RotateKDot",
        "BranchK",
        "BranchWithinK",
    ] {
        assert!(
            kinds.contains(k),
            "navigation.ha's step programs have no {k}: {kinds:?}"
        );
    }
    assert!(seen > 1000, "only {seen} runs through fused code");
}

// ---- random expressions over every op ------------------------------------------------------

/// Literals: ordinary ones, and the edges of `f64` and of the functions' domains.
const LITERALS: [&str; 16] = [
    "0", "1", "2", "3", "0.5", "0.25", "10", "pi", "1e-3", "1e20", "1e300", "1e308", "1e-308",
    "5e-324", "0.0", "7.5",
];

/// A random expression of type `ty` ("real", "vec2" or "bool") over every operator and function,
/// `depth` levels deep. Each literal `c` is written through `lit(c)`, so that the same expression
/// can be written as a constant (`c`) or as a run-time value (`(c * one)`, with `one` a
/// variable that holds 1).
fn expr(rng: &mut Rng, ty: &str, depth: u32, lit: &dyn Fn(&str) -> String) -> String {
    fn pick(rng: &mut Rng, n: usize) -> usize {
        (rng.next_u64() % n as u64) as usize
    }
    let leaf = depth == 0 || pick(rng, 5) == 0;
    match ty {
        "real" if leaf => lit(LITERALS[pick(rng, LITERALS.len())]),
        "real" => {
            let d = depth - 1;
            let k = pick(rng, 29);
            let r = |rng: &mut Rng| expr(rng, "real", d, lit);
            let v = |rng: &mut Rng| expr(rng, "vec2", d, lit);
            let b = |rng: &mut Rng| expr(rng, "bool", d, lit);
            match k {
                0..=4 => {
                    let op = ["+", "-", "*", "/", "^"][k];
                    format!("({} {op} {})", r(rng), r(rng))
                }
                5 => format!("(-{})", r(rng)),
                6..=13 => {
                    let f = ["abs", "sqrt", "exp", "ln", "sin", "cos", "tan", "sign"][k - 6];
                    format!("{f}({})", r(rng))
                }
                14..=16 => {
                    let f = ["atan2", "min", "max"][k - 14];
                    format!("{f}({}, {})", r(rng), r(rng))
                }
                17 => format!("clamp({}, {}, {})", r(rng), r(rng), r(rng)),
                18 | 19 => format!("{}({})", ["norm", "angle"][k - 18], v(rng)),
                20..=22 => {
                    let f = ["dot", "cross", "dist"][k - 20];
                    format!("{f}({}, {})", v(rng), v(rng))
                }
                23 => format!("{}.x", v(rng)),
                24 => format!("{}.y", v(rng)),
                25 => format!("(if {} then {} else {})", b(rng), r(rng), r(rng)),
                26 => format!("angle_between({}, {})", v(rng), v(rng)),
                27 => format!("line_dist({}, {}, {})", v(rng), v(rng), v(rng)),
                _ => r(rng),
            }
        }
        "vec2" if leaf => format!(
            "[{}, {}]",
            expr(rng, "real", 0, lit),
            expr(rng, "real", 0, lit)
        ),
        "vec2" => {
            let d = depth - 1;
            let r = |rng: &mut Rng| expr(rng, "real", d, lit);
            let v = |rng: &mut Rng| expr(rng, "vec2", d, lit);
            let b = |rng: &mut Rng| expr(rng, "bool", d, lit);
            match pick(rng, 11) {
                9 => format!("(if {} then {} else {})", b(rng), v(rng), v(rng)),
                10 => format!("limit({}, {})", v(rng), r(rng)),
                0 => format!("({} + {})", v(rng), v(rng)),
                1 => format!("({} - {})", v(rng), v(rng)),
                2 => format!("({} * {})", r(rng), v(rng)),
                3 => format!("({} * {})", v(rng), r(rng)),
                4 => format!("({} / {})", v(rng), r(rng)),
                5 => format!("(-{})", v(rng)),
                6 => format!("unit({})", v(rng)),
                7 => format!("rotate({}, {})", v(rng), r(rng)),
                _ => format!("[{}, {}]", r(rng), r(rng)),
            }
        }
        _ => {
            let d = depth.saturating_sub(1);
            let r = |rng: &mut Rng| expr(rng, "real", d, lit);
            let b = |rng: &mut Rng| expr(rng, "bool", d, lit);
            match pick(rng, if leaf { 7 } else { 11 }) {
                10 => format!("(if {} then {} else {})", b(rng), b(rng), b(rng)),
                k @ 0..=5 => {
                    let op = ["<", "<=", ">", ">=", "==", "!="][k];
                    format!("({} {op} {})", r(rng), r(rng))
                }
                6 => format!("({} == {} within {})", r(rng), r(rng), r(rng)),
                7 => format!("({} and {})", b(rng), b(rng)),
                8 => format!("({} or {})", b(rng), b(rng)),
                _ => format!("(not {})", b(rng)),
            }
        }
    }
}

/// The value of parameter `name` in `model`: `None` when it is undefined (sema reports it and
/// gives it no finite value).
fn param(model: &Model, name: &str) -> Option<Value> {
    let p = model.params.iter().find(|p| p.name == name).unwrap();
    let finite = match p.value {
        Value::Real(x) => x.is_finite(),
        Value::Vec2([x, y]) => x.is_finite() && y.is_finite(),
        Value::Bool(_) => true,
    };
    finite.then_some(p.value)
}

fn same_value(a: Value, b: Value) -> bool {
    match (a, b) {
        (Value::Real(x), Value::Real(y)) => same(x, y),
        (Value::Vec2(u), Value::Vec2(v)) => same(u[0], v[0]) && same(u[1], v[1]),
        (Value::Bool(p), Value::Bool(q)) => p == q,
        _ => false,
    }
}

/// One random case: three constant expressions (real, vec2, bool) as parameters, evaluated by
/// `sema`, against the same expressions computed at run time by the compiled code, in every
/// domain. Counts the defined and the undefined values.
fn constants_agree(seed: u64, counts: &mut [usize; 2]) -> Result<(), String> {
    let mut rng = Rng::new(seed);
    let konst = |c: &str| c.to_string();
    let runtime = |c: &str| format!("({c} * one)");
    let mut pair = |ty: &str| {
        let s = rng.next_u64();
        let e = expr(&mut Rng::new(s), ty, 4, &konst);
        (e, expr(&mut Rng::new(s), ty, 4, &runtime))
    };
    let (r, r1) = pair("real");
    let (v, v1) = pair("vec2");
    let (b, b1) = pair("bool");
    let src_k = format!(
        "automaton k\nparam pr = {r}\nparam pv = {v}\nparam pb = {b}\nvar x: real = 0\n\
         behaviour a {{ der x = 0 }}\ninitial a\n"
    );
    let src_r = format!(
        "automaton r\nvar one: real = 1\nvar r: real = 0\nvar v: vec2 = [0, 0]\n\
         behaviour a {{ der r = 0 }}\ninitial a\n\
         a -> a when {b1}\na -> a when one > 2 do r := {r1}\na -> a when one > 3 do v := {v1}\n"
    );
    let lk = hexa::load(&src_k, &[]);
    let mk = lk
        .model
        .ok_or_else(|| format!("{src_k}\n{:#?}", lk.diagnostics))?;
    let lr = hexa::load(&src_r, &[]);
    let mr = lr
        .model
        .ok_or_else(|| format!("{src_r}\n{:#?}", lr.diagnostics))?;
    let c = compile(&mr, CompileOptions::default());
    let slot = |name: &str| c.layout.var[mr.vars.iter().position(|x| x.name == name).unwrap()];
    let mut init = c.frame();
    c.var_init
        .run(&mut init)
        .map_err(|t| format!("var_init traps: {t:?}"))?;
    // At run time: each expression's program, in the machine.
    let run = |code: &Code, out: u32, ty: &str| -> Option<Value> {
        let mut f = init.clone();
        code.run(&mut f).ok()?;
        let x = f[out as usize];
        Some(match ty {
            "real" => Value::Real(x),
            "vec2" => Value::Vec2([x, f[out as usize + 1]]),
            _ => Value::Bool(x != 0.0),
        })
    };
    let cases = [
        ("pr", &r, run(&c.edges[1].resets, slot("r"), "real")),
        ("pv", &v, run(&c.edges[2].resets, slot("v"), "vec2")),
        (
            "pb",
            &b,
            run(&c.edges[0].guard, c.edges[0].guard_out, "bool"),
        ),
    ];
    for (name, e, at_run) in cases {
        let konst = param(&mk, name);
        let agree = match (konst, at_run) {
            (Some(k), Some(x)) => same_value(k, x),
            (None, None) => true,
            _ => false,
        };
        counts[konst.is_none() as usize] += 1;
        if !agree {
            return Err(format!(
                "`{e}`: sema {konst:?}, machine {at_run:?}\n{src_k}\n{src_r}"
            ));
        }
    }
    // The same programs, in every domain, at `one = 1` and elsewhere.
    let mut prng = Rng::new(seed ^ 0x5eed);
    for (name, code) in programs(&c) {
        agree(&c, &format!("{src_r}\n{name}"), code, &mut prng, 3)?;
    }
    Ok(())
}

#[test]
fn ops_seen_cases_agree_between_sema_and_the_machine() {
    // The cases of issue 9, as constants and at run time: each undefined in both.
    for (e, ty) in [
        ("clamp(5, 3, 1)", "real"),
        ("min(ln(-1), 1)", "real"),
        ("max(1, ln(-1))", "real"),
        ("sign(ln(-1))", "real"),
        ("abs(ln(-1))", "real"),
        ("unit([0, 0])", "vec2"),
        ("ln(-1) < 0", "bool"),
        ("clamp(2, 1, ln(-1)) >= 0", "bool"),
    ] {
        // `x` takes the value at run time: a reset for a real or vec2, a guard for a bool.
        let (var, edge) = match ty {
            "vec2" => (
                "var x: vec2 = [0, 0]",
                format!("a -> a when one > 2 do x := {e}"),
            ),
            "real" => (
                "var x: real = 0",
                format!("a -> a when one > 2 do x := {e}"),
            ),
            _ => ("var x: real = 0", format!("a -> a when {e}")),
        };
        let src = format!(
            "automaton k\nparam p = {e}\nvar one: real = 1\n{var}\n\
             behaviour a {{ der one = 0 }}\ninitial a\n{edge}\n"
        );
        let loaded = hexa::load(&src, &[]);
        let m = loaded.model.expect("a model");
        assert_eq!(param(&m, "p"), None, "`{e}` is undefined in sema");
        assert!(
            loaded
                .diagnostics
                .iter()
                .any(|d| d.code == hexa::diag::Code::UndefinedValue && d.is_error()),
            "`{e}`: {:#?}",
            loaded.diagnostics
        );
        let c = compile(&m, CompileOptions::default());
        let mut f = c.frame();
        c.var_init.run(&mut f).unwrap();
        let program = if ty == "bool" {
            &c.edges[0].guard
        } else {
            &c.edges[0].resets
        };
        assert!(program.run(&mut f).is_err(), "`{e}` traps at run time");
    }
    // Defined edge cases have one value everywhere.
    for (e, want) in [
        ("atan2(0, 0)", 0.0),
        ("angle([0, 0])", 0.0),
        ("0 ^ 0", 1.0),
        ("(-2) ^ 3", -8.0),
        ("clamp(5, 1, 3)", 3.0),
        ("clamp(2, 2, 2)", 2.0),
        ("norm([3e300, 4e300]) / 1e300", 5.0),
        ("sign(-0.5)", -1.0),
    ] {
        let src = format!(
            "automaton k\nparam p = {e}\nvar x: real = 0\nbehaviour a {{ der x = p }}\ninitial a\n"
        );
        let m = hexa::load(&src, &[]).model.unwrap();
        assert_eq!(param(&m, "p"), Some(Value::Real(want)), "{e}");
    }
}

#[test]
fn ops_random_constant_expressions_have_the_machines_value() {
    let mut counts = [0; 2];
    for seed in 0..400 {
        constants_agree(seed, &mut counts).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    }
    // Both outcomes are common: the grammar reaches the edges of every function.
    let [defined, undefined] = counts;
    assert!(
        defined > 300 && undefined > 100,
        "{defined} defined, {undefined} undefined"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Random automata of the checker's fuzz grammar: every program agrees in every domain.
    #[test]
    fn ops_random_automata_agree_in_every_domain(src in crate::check::fuzz::automaton(), seed in any::<u64>()) {
        if let Err(e) = agree_everywhere(&src, &src, 4, seed) {
            prop_assert!(false, "{}", e);
        }
    }

    /// The same automata and the fuzz targets' grammar: fused and plain step programs agree.
    #[test]
    fn ops_random_automata_fuse_to_the_same_steps(
        src in prop_oneof![crate::check::fuzz::automaton(), crate::check::fuzz::random_automaton()],
        seed in any::<u64>(),
    ) {
        if hexa::load(&src, &[]).model.is_some() {
            if let Err(e) = fused_agrees(&src, &src, 8, seed) {
                prop_assert!(false, "{}", e);
            }
        }
    }
}

/// Found by `ops_random_automata_agree_in_every_domain` on the fuzz targets' grammar
/// (`check::fuzz::random_automaton`, about 4 automata in 1,500): a negative odd power of a box
/// that ends at 0 is bounded as if the 0 were −0 (−∞), but the machine computes
/// `pow(+0, −3)` = +∞ (`Interval::pow` through `recip`). A box holding 0 now gives both
/// infinities for an odd negative power.
#[test]
fn ops_negative_powers_of_a_box_at_zero_agree_in_every_domain() {
    let src = "automaton a\nvar x: real = 0\nbehaviour b { der x = x ^ -3 }\ninitial b\n";
    agree_everywhere(src, "x ^ -3", 4, 0).unwrap_or_else(|e| panic!("{e}"));
    let src = "automaton a\nvar x: real = 0\nbehaviour b { der x = dwell ^ -3 }\ninitial b\n";
    agree_everywhere(src, "dwell ^ -3", 4, 1).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn ops_surface_tests_are_the_machines_comparisons() {
    // The checker decides a comparison by the sign of its surface function; for finite
    // operands that is exactly the machine's comparison.
    let mut rng = Rng::new(3);
    for _ in 0..20_000 {
        let (x, y) = (sample(&mut rng), sample(&mut rng));
        let tol = [0.0, 1e-6, 0.5][(rng.next_u64() % 3) as usize];
        for cmp in [Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge, Cmp::Eq, Cmp::Ne] {
            let (test, s) = cmp.surface(x, y, tol);
            assert_eq!(
                cmp.eval(x, y, tol),
                Some(test.holds(s)),
                "{x} {cmp:?} {y} ± {tol}"
            );
        }
    }
}

/// Shared names (each used twice by the next, in every shape the compiler shares) compile to
/// deferred code, which the machine, the checker's interpreters and the fused steps read alike:
/// the differential tests over every program, closed and with a robot's boolean input.
#[test]
fn ops_shared_names_agree_in_every_domain_and_fuse_to_the_same_steps() {
    for robot in [false, true] {
        let src = crate::generate::shared_chains(6, robot);
        let what = format!("shared_chains(6, {robot})");
        let model = hexa::load(&src, &[])
            .model
            .unwrap_or_else(|| panic!("{what}: no model"));
        let c = compile(&model, CompileOptions::default());
        let kinds: HashSet<String> = programs(&c)
            .iter()
            .flat_map(|(_, code)| code.ops().iter())
            .map(|op| format!("{:?}", op.kind()))
            .collect();
        let mut want = vec![
            "TryCompare",
            "TryWithin",
            "AndT",
            "OrT",
            "NotT",
            "SelectT",
            "Pick",
            "Pick2",
            "PickTrap",
            "FirstTrap",
            "AfterTrap",
            "CheckTrap",
        ];
        if robot {
            want.push("Lift");
        }
        for k in want {
            assert!(kinds.contains(k), "{what}: no {k}: {kinds:?}");
        }
        agree_everywhere(&src, &what, 40, 3).unwrap_or_else(|e| panic!("{e}"));
        fused_agrees(&src, &what, 200, 5).unwrap_or_else(|e| panic!("{e}"));
    }
}
