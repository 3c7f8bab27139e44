//! The checker proper: declarations and the one namespace, dependency order of parameters and
//! definitions, the typing rules of `docs/language.md`, ports, contexts, and the findings that need no
//! analysis (`missing-output`, `require`, `unused`, `exact-equality`).

use super::eval::{constant, Const};
use super::model::*;
use super::{Checked, Override, OverrideError, OverrideErrorKind};
use hexa_diag::{closest, Code, Diagnostic};
use hexa_syntax::ast::{self, BinaryOp, Expr, ExprKind, Ident, Span, Type, UnaryOp};
use std::collections::HashMap;
use std::sync::Arc;

/// What a name in the namespace stands for; the index is into the checker's own lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Decl {
    Param(usize),
    Input(usize),
    Output(usize),
    Var(usize),
    Let(usize),
    Guard(usize),
    Behaviour(usize),
}

impl Decl {
    fn what(self) -> &'static str {
        match self {
            Decl::Param(_) => "a parameter",
            Decl::Input(_) => "an input",
            Decl::Output(_) => "an output",
            Decl::Var(_) => "a variable",
            Decl::Let(_) => "a definition",
            Decl::Guard(_) => "a named guard",
            Decl::Behaviour(_) => "a behaviour",
        }
    }
}

/// Where an expression stands, which decides what it may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ctx {
    /// Parameter values, `require`s, ranges and initial values: numbers and parameters only.
    Const,
    /// Definitions, guards, behaviour lines, edges: everything, `entry` included.
    Run,
    /// The resets of `initial`: no behaviour has been entered yet, so no `entry`.
    Initial,
}

/// The built-in names (docs/language.md, "Built-in names"). A declaration of the same name, or
/// of a built-in function's, shadows it (`shadowed-builtin`).
pub const BUILTIN_NAMES: [&str; 4] = ["t", "dwell", "pi", "entry"];

/// Every built-in name and function name: what a declaration can shadow.
pub fn builtins() -> impl Iterator<Item = &'static str> {
    BUILTIN_NAMES
        .into_iter()
        .chain(Func::ALL.iter().map(|f| f.name()))
}

/// What the built-in `name` is, if it is one.
fn builtin_kind(name: &str) -> Option<&'static str> {
    if Func::from_name(name).is_some() || name == "entry" {
        Some("function")
    } else if BUILTIN_NAMES.contains(&name) {
        Some("name")
    } else {
        None
    }
}

/// What a name of the one namespace is declared as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DeclKind {
    Param,
    Input,
    Output,
    Var,
    Let,
    Guard,
    Behaviour,
}

/// The one namespace of `file`, as the checker resolves names in it: each declared name, what it
/// is and the span of its name where it is declared first (a later declaration of the name is a
/// `duplicate` and enters nothing; one of a built-in's name enters, and shadows the built-in).
pub fn namespace(file: &ast::File) -> HashMap<&str, (DeclKind, Span)> {
    let mut checker = Checker::new(file, &[], PortTable::none());
    checker.declare();
    checker
        .scope
        .into_iter()
        .map(|(name, (decl, span))| {
            let kind = match decl {
                Decl::Param(_) => DeclKind::Param,
                Decl::Input(_) => DeclKind::Input,
                Decl::Output(_) => DeclKind::Output,
                Decl::Var(_) => DeclKind::Var,
                Decl::Let(_) => DeclKind::Let,
                Decl::Guard(_) => DeclKind::Guard,
                Decl::Behaviour(_) => DeclKind::Behaviour,
            };
            (name, (kind, span))
        })
        .collect()
}

pub(super) struct Checker<'a> {
    file: &'a ast::File,
    overrides: &'a [Override],
    /// The plant's ports, which inputs and outputs bind.
    ports: &'a Arc<PortTable>,
    override_errors: Vec<OverrideError>,
    diags: Vec<Diagnostic>,
    scope: HashMap<&'a str, (Decl, Span)>,

    params: Vec<&'a ast::Param>,
    inputs: Vec<&'a ast::Input>,
    outputs: Vec<&'a ast::Output>,
    vars: Vec<&'a ast::Var>,
    lets: Vec<&'a ast::Let>,
    guards: Vec<&'a ast::GuardDef>,
    behaviours: Vec<&'a ast::Behaviour>,

    /// Per parameter: its type and value once checked.
    param_ty: Vec<Option<Type>>,
    param_val: Vec<Option<Value>>,
    /// Per definition (ast index): its id in the model's dependency order, and its type.
    let_id: Vec<Option<(LetId, Type)>>,
    guard_id: Vec<Option<(GuardId, Type)>>,
    /// Per definition and guard (model ids): its value takes an `entry(...)`, directly or not.
    let_entry: Vec<bool>,
    guard_entry: Vec<bool>,
    entries: Vec<EntryInfo>,
    /// Inside `entry(...)` now.
    in_entry: bool,
    /// How many "did you mean" searches are left: each looks at every name.
    suggestions_left: usize,
    /// The names an `unknown-name` suggested, which are not also reported `unused`.
    suggested: std::collections::HashSet<&'a str>,
    /// The variable whose initial value is being typed, for the help of a name it cannot use.
    initial_of: Option<&'a str>,
}

fn ident_str(i: &Ident) -> &str {
    &i.name
}

impl<'a> Checker<'a> {
    pub(super) fn new(
        file: &'a ast::File,
        overrides: &'a [Override],
        ports: &'a Arc<PortTable>,
    ) -> Checker<'a> {
        Checker {
            file,
            overrides,
            ports,
            override_errors: Vec::new(),
            diags: Vec::new(),
            scope: HashMap::new(),
            params: Vec::new(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            vars: Vec::new(),
            lets: Vec::new(),
            guards: Vec::new(),
            behaviours: Vec::new(),
            param_ty: Vec::new(),
            param_val: Vec::new(),
            let_id: Vec::new(),
            guard_id: Vec::new(),
            let_entry: Vec::new(),
            guard_entry: Vec::new(),
            entries: Vec::new(),
            in_entry: false,
            suggestions_left: 64,
            suggested: Default::default(),
            initial_of: None,
        }
    }

    fn error(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    pub(super) fn run(mut self) -> Checked {
        self.declare();
        let params = self.check_params();
        let (lets, guards) = self.check_definitions();
        let inputs = self.check_inputs();
        let (outputs, output_ports) = self.check_outputs();
        let vars = self.check_vars();
        let behaviours = self.check_behaviours(&outputs);
        let (initial, initial_resets) = self.check_initial();
        let edges = self.check_edges();
        let requires = self.check_requires();
        self.report_unused();

        let malformed = !self.override_errors.is_empty()
            || self
                .diags
                .iter()
                .any(|d| d.is_error() && d.code.is_malformed());
        // A port that did not resolve is an error that makes the file malformed.
        let inputs: Option<Vec<InputInfo>> = inputs.into_iter().collect();
        let outputs: Option<Vec<OutputInfo>> = outputs
            .into_iter()
            .zip(output_ports)
            .map(|(o, p)| p.map(|port| OutputInfo { port, ..o }))
            .collect();
        let model = match (malformed, initial, inputs, outputs) {
            (false, Some(initial), Some(inputs), Some(outputs)) => Some(Model {
                name: self.file.name.name.clone(),
                params,
                requires,
                inputs,
                outputs,
                vars,
                lets: lets.into_iter().flatten().collect(),
                guards: guards.into_iter().flatten().collect(),
                entries: std::mem::take(&mut self.entries),
                behaviours,
                initial,
                initial_resets,
                edges,
                ports: self.ports.clone(),
            }),
            _ => None,
        };
        Checked {
            model,
            diagnostics: self.diags,
            override_errors: self.override_errors,
        }
    }

    // ---- declarations ---------------------------------------------------------------------------

    fn declare(&mut self) {
        let file = self.file;
        for item in &file.items {
            let (name, decl) = match item {
                ast::Item::Param(p) => (&p.name, Decl::Param(self.params.len())),
                ast::Item::Input(x) => (&x.name, Decl::Input(self.inputs.len())),
                ast::Item::Output(x) => (&x.name, Decl::Output(self.outputs.len())),
                ast::Item::Var(x) => (&x.name, Decl::Var(self.vars.len())),
                ast::Item::Let(x) => (&x.name, Decl::Let(self.lets.len())),
                ast::Item::Guard(x) => (&x.name, Decl::Guard(self.guards.len())),
                ast::Item::Behaviour(x) => (&x.name, Decl::Behaviour(self.behaviours.len())),
                ast::Item::Require(_) | ast::Item::Initial(_) | ast::Item::Edge(_) => continue,
            };
            if let Some((prev, prev_span)) = self.scope.get(name.name.as_str()).copied() {
                self.error(
                    Diagnostic::error(
                        Code::Duplicate,
                        name.span,
                        format!("`{}` is declared twice", name.name),
                    )
                    .with_label(format!("declared again here as {}", decl.what()))
                    .with_secondary(prev_span, format!("first declared here as {}", prev.what()))
                    .with_note("every name is declared once, in a single namespace"),
                );
                continue;
            }
            if let Some(what) = builtin_kind(&name.name) {
                self.error(
                    Diagnostic::note(
                        Code::ShadowedBuiltin,
                        name.span,
                        format!("`{}` shadows the built-in {what} `{}`", name.name, name.name),
                    )
                    .with_label(format!("in this file `{}` is {}", name.name, decl.what()))
                    .with_note(format!(
                        "the built-in `{}` cannot be used in this file; rename the declaration to use it",
                        name.name
                    )),
                );
            }
            self.scope.insert(ident_str(name), (decl, name.span));
            match item {
                ast::Item::Param(p) => self.params.push(p),
                ast::Item::Input(x) => self.inputs.push(x),
                ast::Item::Output(x) => self.outputs.push(x),
                ast::Item::Var(x) => self.vars.push(x),
                ast::Item::Let(x) => self.lets.push(x),
                ast::Item::Guard(x) => self.guards.push(x),
                ast::Item::Behaviour(x) => self.behaviours.push(x),
                _ => {}
            }
        }
        self.param_ty = vec![None; self.params.len()];
        self.param_val = vec![None; self.params.len()];
        self.let_id = vec![None; self.lets.len()];
        self.guard_id = vec![None; self.guards.len()];
    }

    /// Every name written in an expression of the file, whatever it resolves to.
    fn names_written(&self) -> std::collections::HashSet<&'a str> {
        let mut out = std::collections::HashSet::new();
        let file = self.file;
        let mut visit = |e: &'a Expr| {
            e.each_name(&mut |i| {
                out.insert(i.name.as_str());
            })
        };
        for item in &file.items {
            match item {
                ast::Item::Param(x) => visit(&x.value),
                ast::Item::Require(x) => visit(&x.cond),
                ast::Item::Input(x) => x
                    .range
                    .iter()
                    .for_each(|r| range_exprs(r).for_each(&mut visit)),
                ast::Item::Output(x) => x.default.iter().for_each(&mut visit),
                ast::Item::Var(x) => {
                    visit(&x.init);
                    x.range
                        .iter()
                        .for_each(|r| range_exprs(r).for_each(&mut visit));
                }
                ast::Item::Let(x) => visit(&x.value),
                ast::Item::Guard(x) => visit(&x.value),
                ast::Item::Behaviour(b) => {
                    for l in &b.lines {
                        match l {
                            ast::BehaviourLine::Der { value, .. }
                            | ast::BehaviourLine::Set { value, .. } => visit(value),
                            ast::BehaviourLine::Invariant { cond, .. } => visit(cond),
                        }
                    }
                }
                ast::Item::Initial(x) => x.resets.iter().for_each(|a| visit(&a.value)),
                ast::Item::Edge(x) => {
                    visit(&x.guard);
                    x.resets.iter().for_each(|a| visit(&a.value));
                }
            }
        }
        out
    }

    // ---- dependency order -----------------------------------------------------------------------

    /// The declarations of the kinds `keep` selects that `e` names, syntactically.
    fn deps_of(&self, e: &Expr, keep: fn(Decl) -> Option<usize>, out: &mut Vec<usize>) {
        e.each_name(&mut |i| {
            if let Some(k) = self.scope.get(i.name.as_str()).and_then(|(d, _)| keep(*d)) {
                out.push(k);
            }
        });
    }

    /// Orders nodes `0..n` so that each comes after what it depends on, file order otherwise
    /// (`order::topological`). Reports every cycle; its members are left out.
    fn order(&mut self, deps: &[Vec<usize>], name: impl Fn(usize) -> (String, Span)) -> Vec<usize> {
        let out = super::order::topological(deps);
        if out.len() < deps.len() {
            self.report_cycles(deps, &name);
        }
        out
    }

    fn report_cycles(&mut self, deps: &[Vec<usize>], name: &impl Fn(usize) -> (String, Span)) {
        let mut g = petgraph::graph::DiGraph::<usize, ()>::new();
        let nodes: Vec<_> = (0..deps.len()).map(|i| g.add_node(i)).collect();
        for (i, ds) in deps.iter().enumerate() {
            for &d in ds {
                g.add_edge(nodes[i], nodes[d], ());
            }
        }
        let mut sccs = petgraph::algo::tarjan_scc(&g);
        sccs.iter_mut().for_each(|c| c.sort());
        sccs.sort();
        for scc in sccs {
            let members: Vec<usize> = scc.iter().map(|n| g[*n]).collect();
            let first = members[0];
            let is_cycle = members.len() > 1 || deps[first].contains(&first);
            if !is_cycle {
                continue;
            }
            let (first_name, first_span) = name(first);
            let mut path: Vec<String> = cycle_path(deps, &members)
                .into_iter()
                .map(|m| format!("`{}`", name(m).0))
                .collect();
            path.push(format!("`{first_name}`"));
            let mut d = Diagnostic::error(
                Code::Cycle,
                first_span,
                format!("`{first_name}` is defined in terms of itself"),
            )
            .with_note(format!("the cycle: {}", path.join(" uses ")));
            for &m in &members[1..] {
                let (n, s) = name(m);
                d = d.with_secondary(s, format!("`{n}` is part of the cycle"));
            }
            self.error(d.with_help("break the cycle: definitions cannot refer back to themselves"));
        }
    }

    // ---- parameters -----------------------------------------------------------------------------

    fn check_params(&mut self) -> Vec<ParamInfo> {
        let deps: Vec<Vec<usize>> = self
            .params
            .iter()
            .map(|p| {
                let mut out = Vec::new();
                self.deps_of(
                    &p.value,
                    |d| match d {
                        Decl::Param(i) => Some(i),
                        _ => None,
                    },
                    &mut out,
                );
                out
            })
            .collect();
        let params = self.params.clone();
        let order = self.order(&deps, |i| {
            (params[i].name.name.clone(), params[i].name.span)
        });
        let overrides = self.overrides;
        for i in order {
            let p = self.params[i];
            let Some(te) = self.expr(&p.value, Ctx::Const) else {
                continue;
            };
            if let Some(ann) = p.ty {
                if ann.ty != te.ty {
                    self.error(
                        Diagnostic::error(
                            Code::Type,
                            p.value.span,
                            format!(
                                "the parameter `{}` is declared `{}` but its value is `{}`",
                                p.name.name, ann.ty, te.ty
                            ),
                        )
                        .with_secondary(ann.span, "declared here"),
                    );
                    continue;
                }
            }
            self.param_ty[i] = Some(te.ty);
            // An override replaces the value (the last one given wins).
            let given = overrides.iter().rposition(|o| o.name == p.name.name);
            if let Some(index) = given {
                let o = &overrides[index];
                if o.value.ty() == te.ty {
                    self.param_val[i] = Some(o.value);
                } else {
                    self.override_errors.push(OverrideError {
                        index,
                        kind: OverrideErrorKind::WrongType {
                            expected: te.ty,
                            declared: p.name.span,
                        },
                    });
                }
                continue;
            }
            match constant(&te, &self.param_val) {
                Const::Value(v) => self.param_val[i] = Some(v),
                Const::Undefined { trap } => self.error(
                    Diagnostic::error(
                        Code::UndefinedValue,
                        p.value.span,
                        format!("the parameter `{}` has no finite value", p.name.name),
                    )
                    .with_label(undefined_label(trap)),
                ),
                Const::NotConstant => {}
            }
        }
        // Overrides of names that are no parameter.
        for (index, o) in overrides.iter().enumerate() {
            let kind = match self.scope.get(o.name.as_str()).copied() {
                Some((Decl::Param(_), _)) => continue,
                Some((d, declared)) => OverrideErrorKind::NotAParameter {
                    what: d.what(),
                    declared,
                },
                None => OverrideErrorKind::Unknown,
            };
            self.override_errors.push(OverrideError { index, kind });
        }
        self.params
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let ty = self.param_ty[i].unwrap_or(Type::Real);
                ParamInfo {
                    name: p.name.name.clone(),
                    ty,
                    // A parameter with no value (an error) is NaN, of its type's width.
                    value: self.param_val[i].unwrap_or(match ty {
                        Type::Vec2 => Value::Vec2([f64::NAN; 2]),
                        _ => Value::Real(f64::NAN),
                    }),
                    span: p.span,
                }
            })
            .collect()
    }

    // ---- definitions ----------------------------------------------------------------------------

    /// `let`s and named guards, in one dependency order; returns them indexed by their model ids.
    fn check_definitions(&mut self) -> (Vec<Option<LetInfo>>, Vec<Option<GuardInfo>>) {
        // Nodes: lets 0..L, then guards L..L+G.
        let nl = self.lets.len();
        let keep = |d: Decl| -> Option<usize> {
            match d {
                Decl::Let(i) => Some(i),
                Decl::Guard(i) => Some(usize::MAX - i),
                _ => None,
            }
        };
        let mut deps = Vec::with_capacity(nl + self.guards.len());
        let values: Vec<&Expr> = self
            .lets
            .iter()
            .map(|l| &l.value)
            .chain(self.guards.iter().map(|g| &g.value))
            .collect();
        for v in &values {
            let mut out = Vec::new();
            self.deps_of(v, keep, &mut out);
            let out = out
                .into_iter()
                .map(|k| {
                    if k > usize::MAX / 2 {
                        nl + (usize::MAX - k)
                    } else {
                        k
                    }
                })
                .collect();
            deps.push(out);
        }
        let (lets, guards) = (self.lets.clone(), self.guards.clone());
        let order = self.order(&deps, |i| {
            if i < nl {
                (lets[i].name.name.clone(), lets[i].name.span)
            } else {
                (guards[i - nl].name.name.clone(), guards[i - nl].name.span)
            }
        });
        let mut let_out = Vec::new();
        let mut guard_out = Vec::new();
        for i in order {
            if i < nl {
                let l = self.lets[i];
                let value = self.expr(&l.value, Ctx::Run);
                if let Some(value) = value {
                    self.let_entry.push(self.takes_entry(&value));
                    self.let_id[i] = Some((LetId(let_out.len() as u32), value.ty));
                    let_out.push(Some(LetInfo {
                        name: l.name.name.clone(),
                        value,
                        span: l.span,
                    }));
                }
            } else {
                let g = self.guards[i - nl];
                let Some(value) = self.expr(&g.value, Ctx::Run) else {
                    continue;
                };
                if value.ty != Type::Bool {
                    self.error(
                        Diagnostic::error(
                            Code::Type,
                            g.value.span,
                            format!(
                                "the guard `{}` must be a `bool`, but it is a `{}`",
                                g.name.name, value.ty
                            ),
                        )
                        .with_help("a named guard is a condition; use `let` for other values"),
                    );
                    continue;
                }
                self.guard_entry.push(self.takes_entry(&value));
                self.guard_id[i - nl] = Some((GuardId(guard_out.len() as u32), value.ty));
                guard_out.push(Some(GuardInfo {
                    name: g.name.name.clone(),
                    value,
                    span: g.span,
                }));
            }
        }
        (let_out, guard_out)
    }

    /// Whether `e` takes an `entry(...)`, itself or through the definitions it names.
    fn takes_entry(&self, e: &TExpr) -> bool {
        let mut found = false;
        e.walk(&mut |x| match x.kind {
            TExprKind::Entry(_) => found = true,
            TExprKind::Let(l) => found |= self.let_entry[l.index()],
            TExprKind::Guard(g) => found |= self.guard_entry[g.index()],
            _ => {}
        });
        found
    }

    // ---- ports ----------------------------------------------------------------------------------

    /// The port `port` of the plant's table that the item `name` of type `ty` binds in direction
    /// `dir`; `None` (reported) when the table has no such port, or it goes the other way or
    /// carries another type.
    fn port(
        &mut self,
        name: &Ident,
        ty: &ast::TypeAnn,
        port: &ast::PortRef,
        dir: Direction,
    ) -> Option<PortId> {
        let ports = self.ports;
        let Some(p) = ports.id(&port.path) else {
            let names: Vec<&str> = ports
                .iter()
                .filter(|(_, p)| p.direction == dir)
                .map(|(_, p)| p.name.as_str())
                .collect();
            let mut d = Diagnostic::error(
                Code::UnknownName,
                port.span,
                format!("there is no port `{}`", port.path),
            );
            let kind = if dir == Direction::In {
                "input"
            } else {
                "output"
            };
            d = match closest(&port.path, names.iter().copied()) {
                Some(s) => d.with_suggestion(s),
                None if names.is_empty() => {
                    d.with_note(format!("{} declares no {kind} ports", ports.plant()))
                }
                None => d.with_note(format!("the {kind} ports: {}", names.join(", "))),
            };
            self.error(d);
            return None;
        };
        let decl = ports.decl(p);
        if decl.direction != dir {
            let (is, want) = match dir {
                Direction::In => ("an output port", "`input ... from`"),
                Direction::Out => ("an input port", "`output ... to`"),
            };
            self.error(
                Diagnostic::error(
                    Code::Port,
                    port.span,
                    format!("`{}` is {is}; it cannot be bound by {want}", decl.name),
                )
                .with_secondary(name.span, "declared here"),
            );
            return None;
        }
        if decl.ty != ty.ty {
            self.error(
                Diagnostic::error(
                    Code::Type,
                    ty.span,
                    format!(
                        "the port `{}` carries a `{}`, not a `{}`",
                        decl.name, decl.ty, ty.ty
                    ),
                )
                .with_secondary(port.span, "the port"),
            );
            return None;
        }
        Some(p)
    }

    fn range(&mut self, r: &ast::RangeSpec, ty: Type) -> Option<Range> {
        let interval = |this: &mut Self, lo: &Expr, hi: &Expr| -> Option<[f64; 2]> {
            let lo_v = this.const_real(lo)?;
            let hi_v = this.const_real(hi)?;
            if lo_v > hi_v {
                this.error(
                    Diagnostic::error(
                        Code::Context,
                        lo.span.to(hi.span),
                        format!("this range is empty: {lo_v} > {hi_v}"),
                    )
                    .with_help("a range is `[lo, hi]` with lo <= hi"),
                );
                return None;
            }
            Some([lo_v, hi_v])
        };
        match (r, ty) {
            (ast::RangeSpec::Scalar { lo, hi, .. }, Type::Real) => {
                let [lo, hi] = interval(self, lo, hi)?;
                Some(Range::Real { lo, hi })
            }
            (ast::RangeSpec::Scalar { lo, hi, .. }, Type::Vec2) => {
                let x = interval(self, lo, hi)?;
                Some(Range::Vec2 { x, y: x })
            }
            (ast::RangeSpec::Vec2 { x, y, .. }, Type::Vec2) => {
                let x = interval(self, &x.0, &x.1);
                let y = interval(self, &y.0, &y.1);
                Some(Range::Vec2 { x: x?, y: y? })
            }
            (ast::RangeSpec::Vec2 { span, .. }, Type::Real) => {
                self.error(
                    Diagnostic::error(
                        Code::Type,
                        *span,
                        "a `real` takes one range `[lo, hi]`, not two",
                    )
                    .with_help("two ranges `[xlo, xhi] [ylo, yhi]` are for a `vec2`"),
                );
                None
            }
            (r, Type::Bool) => {
                self.error(Diagnostic::error(
                    Code::Type,
                    r.span(),
                    "a `bool` has no range",
                ));
                None
            }
        }
    }

    fn const_real(&mut self, e: &Expr) -> Option<f64> {
        let te = self.expr(e, Ctx::Const)?;
        if te.ty != Type::Real {
            self.error(Diagnostic::error(
                Code::Type,
                e.span,
                format!("a range bound must be a `real`, but this is a `{}`", te.ty),
            ));
            return None;
        }
        match constant(&te, &self.param_val) {
            Const::Value(Value::Real(x)) => Some(x),
            Const::Undefined { trap } => {
                self.error(
                    Diagnostic::error(
                        Code::UndefinedValue,
                        e.span,
                        "a range bound is not a finite number",
                    )
                    .with_label(undefined_label(trap)),
                );
                None
            }
            _ => None,
        }
    }

    /// The inputs, `None` for one whose port did not resolve (reported).
    fn check_inputs(&mut self) -> Vec<Option<InputInfo>> {
        let inputs = self.inputs.clone();
        inputs
            .iter()
            .map(|x| {
                let port = self.port(&x.name, &x.ty, &x.port, Direction::In);
                let range = x.range.as_ref().and_then(|r| self.range(r, x.ty.ty));
                Some(InputInfo {
                    name: x.name.name.clone(),
                    ty: x.ty.ty,
                    port: port?,
                    range,
                    span: x.span,
                })
            })
            .collect()
    }

    /// The outputs, and per output its port (`None` where it did not resolve: reported; the
    /// output's `port` is then a placeholder).
    fn check_outputs(&mut self) -> (Vec<OutputInfo>, Vec<Option<PortId>>) {
        let outputs = self.outputs.clone();
        let mut bound: HashMap<PortId, Span> = HashMap::new();
        outputs
            .iter()
            .map(|x| {
                let port = self.port(&x.name, &x.ty, &x.port, Direction::Out);
                if let Some(p) = port {
                    if let Some(prev) = bound.insert(p, x.port.span) {
                        self.error(
                            Diagnostic::error(
                                Code::Duplicate,
                                x.port.span,
                                format!("two outputs write the port `{}`", x.port.path),
                            )
                            .with_secondary(prev, "first bound here"),
                        );
                    }
                }
                let default = x.default.as_ref().and_then(|e| {
                    let te = self.expr(e, Ctx::Run)?;
                    self.expect_type(&te, x.ty.ty, || {
                        format!("the default of the output `{}`", x.name.name)
                    })
                });
                let info = OutputInfo {
                    name: x.name.name.clone(),
                    ty: x.ty.ty,
                    port: port.unwrap_or(PortId::new(0)),
                    default,
                    span: x.span,
                };
                (info, port)
            })
            .unzip()
    }

    fn check_vars(&mut self) -> Vec<VarInfo> {
        let vars = self.vars.clone();
        vars.iter()
            .map(|x| {
                self.initial_of = Some(x.name.name.as_str());
                let init = self.expr(&x.init, Ctx::Const);
                self.initial_of = None;
                let init = init.and_then(|te| {
                    self.expect_type(&te, x.ty.ty, || {
                        format!("the initial value of `{}`", x.name.name)
                    })
                });
                // A constant initial value that is NaN or infinite (`ln(0)`) would stop every
                // run at its start; it is reported here, where it is written.
                if let Some(Const::Undefined { trap }) =
                    init.as_ref().map(|te| constant(te, &self.param_val))
                {
                    self.error(
                        Diagnostic::error(
                            Code::UndefinedValue,
                            x.init.span,
                            format!(
                                "the initial value of `{}` is not a finite number",
                                x.name.name
                            ),
                        )
                        .with_label(undefined_label(trap)),
                    );
                }
                let range = x.range.as_ref().and_then(|r| self.range(r, x.ty.ty));
                VarInfo {
                    name: x.name.name.clone(),
                    ty: x.ty.ty,
                    init: init.unwrap_or_else(|| placeholder(x.ty.ty, x.init.span)),
                    range,
                    span: x.span,
                }
            })
            .collect()
    }

    /// Checks that `te` has type `want`; `what` names the place for the message.
    fn expect_type(
        &mut self,
        te: &TExpr,
        want: Type,
        what: impl FnOnce() -> String,
    ) -> Option<TExpr> {
        if te.ty == want {
            return Some(te.clone());
        }
        self.error(
            Diagnostic::error(
                Code::Type,
                te.span,
                format!("{} must be a `{want}`, but this is a `{}`", what(), te.ty),
            )
            .with_label(format!("a `{}`", te.ty))
            .with_note("there is no implicit conversion"),
        );
        None
    }

    // ---- behaviours -----------------------------------------------------------------------------

    /// Resolves `name` as a variable written by `der` or `:=` (`how`).
    fn var_target(&mut self, name: &Ident, how: &str) -> Option<VarId> {
        match self.scope.get(name.name.as_str()).copied() {
            Some((Decl::Var(i), _)) => Some(VarId(i as u32)),
            Some((d, decl_span)) => {
                self.error(
                    Diagnostic::error(
                        Code::Context,
                        name.span,
                        format!(
                            "`{how}` applies only to variables, but `{}` is {}",
                            name.name,
                            d.what()
                        ),
                    )
                    .with_secondary(decl_span, "declared here"),
                );
                None
            }
            None => {
                self.unknown(name, "variable");
                None
            }
        }
    }

    fn check_behaviours(&mut self, outputs: &[OutputInfo]) -> Vec<BehaviourInfo> {
        let behaviours = self.behaviours.clone();
        let mut out = Vec::with_capacity(behaviours.len());
        for b in behaviours {
            let mut flows: Vec<Flow> = Vec::new();
            let mut set: Vec<Option<(TExpr, Span)>> = vec![None; outputs.len()];
            let mut set_seen: Vec<Option<Span>> = vec![None; outputs.len()];
            let mut invariants = Vec::new();
            let mut der_seen: HashMap<VarId, Span> = HashMap::new();
            for line in &b.lines {
                match line {
                    ast::BehaviourLine::Der { var, value, span } => {
                        let id = self.var_target(var, "der");
                        let te = self.expr(value, Ctx::Run);
                        let Some(id) = id else { continue };
                        if let Some(prev) = der_seen.insert(id, *span) {
                            self.error(
                                Diagnostic::error(
                                    Code::Duplicate,
                                    *span,
                                    format!(
                                        "`der {}` is given twice in `{}`",
                                        var.name, b.name.name
                                    ),
                                )
                                .with_secondary(prev, "first given here"),
                            );
                            continue;
                        }
                        let vty = self.vars[id.index()].ty.ty;
                        if vty == Type::Bool {
                            self.error(
                                Diagnostic::error(
                                    Code::Type,
                                    var.span,
                                    format!(
                                        "`{}` is a `bool` variable; it has no derivative",
                                        var.name
                                    ),
                                )
                                .with_help("a `bool` variable changes only by `:=` on an edge"),
                            );
                            continue;
                        }
                        let Some(te) = te else { continue };
                        if let Some(te) = self
                            .expect_type(&te, vty, || format!("the derivative of `{}`", var.name))
                        {
                            flows.push(Flow {
                                var: id,
                                value: te,
                                span: *span,
                            });
                        }
                    }
                    ast::BehaviourLine::Set {
                        output,
                        value,
                        span,
                    } => {
                        let te = self.expr(value, Ctx::Run);
                        let id = match self.scope.get(output.name.as_str()).copied() {
                            Some((Decl::Output(i), _)) => i,
                            Some((d, decl_span)) => {
                                let mut diag = Diagnostic::error(
                                    Code::Context,
                                    output.span,
                                    format!(
                                        "only outputs are set in a behaviour, but `{}` is {}",
                                        output.name,
                                        d.what()
                                    ),
                                )
                                .with_secondary(decl_span, "declared here");
                                if let Decl::Var(_) = d {
                                    diag = diag.with_help(format!("a variable changes by `der {} = ...` or by `{} := ...` on an edge", output.name, output.name));
                                }
                                self.error(diag);
                                continue;
                            }
                            None => {
                                self.unknown(output, "output");
                                continue;
                            }
                        };
                        if let Some(prev) = set_seen[id] {
                            self.error(
                                Diagnostic::error(
                                    Code::Duplicate,
                                    *span,
                                    format!("`{}` is set twice in `{}`", output.name, b.name.name),
                                )
                                .with_secondary(prev, "first set here"),
                            );
                            continue;
                        }
                        set_seen[id] = Some(*span);
                        let Some(te) = te else { continue };
                        if let Some(te) = self.expect_type(&te, outputs[id].ty, || {
                            format!("the output `{}`", output.name)
                        }) {
                            set[id] = Some((te, *span));
                        }
                    }
                    ast::BehaviourLine::Invariant { cond, .. } => {
                        if let Some(te) = self.expr(cond, Ctx::Run) {
                            if let Some(te) =
                                self.expect_type(&te, Type::Bool, || "an invariant".to_string())
                            {
                                invariants.push(te);
                            }
                        }
                    }
                }
            }
            let mut outs = Vec::with_capacity(outputs.len());
            for (i, o) in outputs.iter().enumerate() {
                let v = set[i]
                    .take()
                    .map(|(te, _)| te)
                    .or_else(|| o.default.clone());
                if v.is_none() && set_seen[i].is_none() && self.outputs[i].default.is_none() {
                    self.error(
                        Diagnostic::error(
                            Code::MissingOutput,
                            b.name.span,
                            format!("the behaviour `{}` sets no value for the output `{}`", b.name.name, o.name),
                        )
                        .with_secondary(self.outputs[i].name.span, "the output, declared without a default")
                        .with_help(format!(
                            "add `{} = ...` to the behaviour, or give the output a default: `output {}: {} to {} = ...`",
                            o.name, o.name, o.ty, self.outputs[i].port.path
                        )),
                    );
                }
                outs.push(v);
            }
            out.push(BehaviourInfo {
                name: b.name.name.clone(),
                flows,
                outputs: outs,
                invariants,
                span: b.span,
                name_span: b.name.span,
            });
        }
        out
    }

    // ---- initial and edges ----------------------------------------------------------------------

    fn behaviour_ref(&mut self, name: &Ident) -> Option<BehaviourId> {
        match self.scope.get(name.name.as_str()).copied() {
            Some((Decl::Behaviour(i), _)) => Some(BehaviourId(i as u32)),
            Some((d, decl_span)) => {
                self.error(
                    Diagnostic::error(
                        Code::Context,
                        name.span,
                        format!("`{}` is {}, not a behaviour", name.name, d.what()),
                    )
                    .with_secondary(decl_span, "declared here"),
                );
                None
            }
            None => {
                self.unknown(name, "behaviour");
                None
            }
        }
    }

    fn resets(&mut self, assigns: &[ast::Assign], ctx: Ctx) -> Vec<Reset> {
        let mut out = Vec::new();
        let mut seen: HashMap<VarId, Span> = HashMap::new();
        for a in assigns {
            let id = self.var_target(&a.var, ":=");
            let te = self.expr(&a.value, ctx);
            let Some(id) = id else { continue };
            if let Some(prev) = seen.insert(id, a.span) {
                self.error(
                    Diagnostic::error(
                        Code::Duplicate,
                        a.span,
                        format!("`{}` is assigned twice", a.var.name),
                    )
                    .with_secondary(prev, "first assigned here")
                    .with_note("the assignments of an edge are applied together"),
                );
                continue;
            }
            let Some(te) = te else { continue };
            if ctx == Ctx::Initial && self.takes_entry(&te) {
                self.error(
                    Diagnostic::error(
                        Code::Context,
                        a.value.span,
                        "this value takes an `entry(...)`, which has no meaning in `initial`",
                    )
                    .with_note("the resets of `initial` run before any behaviour is entered"),
                );
                continue;
            }
            let vty = self.vars[id.index()].ty.ty;
            if let Some(te) = self.expect_type(&te, vty, || {
                format!("the value assigned to `{}`", a.var.name)
            }) {
                out.push(Reset {
                    var: id,
                    value: te,
                    span: a.span,
                });
            }
        }
        out
    }

    fn check_initial(&mut self) -> (Option<BehaviourId>, Vec<Reset>) {
        let file = self.file;
        let initials: Vec<&ast::Initial> = file
            .items
            .iter()
            .filter_map(|i| match i {
                ast::Item::Initial(x) => Some(x),
                _ => None,
            })
            .collect();
        let Some(first) = initials.first() else {
            let mut d = Diagnostic::error(
                Code::MissingInitial,
                file.name.span,
                format!(
                    "the automaton `{}` has no `initial` behaviour",
                    file.name.name
                ),
            );
            d = match self.behaviours.first() {
                Some(b) => d.with_help(format!("add `initial {}`", b.name.name)),
                None => d.with_help("declare a behaviour and add `initial NAME`"),
            };
            self.error(d);
            return (None, Vec::new());
        };
        for extra in &initials[1..] {
            self.error(
                Diagnostic::error(Code::Duplicate, extra.span, "a second `initial`")
                    .with_secondary(first.span, "the first `initial`")
                    .with_note("an automaton starts in exactly one behaviour"),
            );
        }
        let target = self.behaviour_ref(&first.target);
        let resets = self.resets(&first.resets, Ctx::Initial);
        (target, resets)
    }

    fn check_edges(&mut self) -> Vec<EdgeInfo> {
        let file = self.file;
        let mut out = Vec::new();
        for item in &file.items {
            let ast::Item::Edge(e) = item else { continue };
            let source = match &e.source {
                ast::EdgeSource::Any(_) => Some(Source::Any),
                ast::EdgeSource::Named(n) => self.behaviour_ref(n).map(Source::Behaviour),
            };
            let target = self.behaviour_ref(&e.target);
            let guard = self
                .expr(&e.guard, Ctx::Run)
                .and_then(|te| self.expect_type(&te, Type::Bool, || "an edge's guard".to_string()));
            let resets = self.resets(&e.resets, Ctx::Run);
            let allows = self.allows(&e.allows);
            if let (Some(source), Some(target), Some(guard)) = (source, target, guard) {
                out.push(EdgeInfo {
                    source,
                    target,
                    guard,
                    resets,
                    span: e.span,
                    allows,
                    parallel: (1, 1),
                });
            }
        }
        // Each edge's place among those joining the same two behaviours: one count per pair.
        let mut count: HashMap<(Source, BehaviourId), u32> = HashMap::new();
        for e in &mut out {
            let k = count.entry((e.source, e.target)).or_insert(0);
            *k += 1;
            e.parallel.0 = *k;
        }
        for e in &mut out {
            e.parallel.1 = count[&(e.source, e.target)];
        }
        out
    }

    /// The codes of an edge's `allow`s: each a finding code (else `unknown-name`), one that may
    /// be allowed (else `context`), given once (else `duplicate`).
    fn allows(&mut self, allows: &[ast::Allow]) -> Vec<Code> {
        let mut out: Vec<(Code, Span)> = Vec::new();
        for a in allows {
            let Ok(code) = a.code.parse::<Code>() else {
                let mut d = Diagnostic::error(
                    Code::UnknownName,
                    a.span,
                    format!("`{}` is not a finding code", a.code),
                )
                .with_label("no such code");
                let names = Code::ALL.iter().map(|c| c.as_str());
                if let Some(s) = closest(&a.code, names) {
                    d = d.with_suggestion(s);
                }
                self.error(d);
                continue;
            };
            if !ALLOWABLE.contains(&code) {
                let list: Vec<String> = ALLOWABLE.iter().map(|c| format!("`{c}`")).collect();
                self.error(
                    Diagnostic::error(
                        Code::Context,
                        a.span,
                        format!("`{code}` cannot be allowed on an edge"),
                    )
                    .with_label("not allowable")
                    .with_note(format!(
                        "an edge can allow {} only: the other findings are mistakes or open questions, to fix in the automaton",
                        list.join(", ")
                    )),
                );
                continue;
            }
            if let Some((_, first)) = out.iter().find(|(c, _)| *c == code) {
                let first = *first;
                self.error(
                    Diagnostic::error(
                        Code::Duplicate,
                        a.span,
                        format!("`{code}` is allowed twice on this edge"),
                    )
                    .with_label("allowed again here")
                    .with_secondary(first, "first allowed here"),
                );
                continue;
            }
            out.push((code, a.span));
        }
        out.into_iter().map(|(c, _)| c).collect()
    }

    fn check_requires(&mut self) -> Vec<RequireInfo> {
        let file = self.file;
        let mut out = Vec::new();
        for item in &file.items {
            let ast::Item::Require(r) = item else {
                continue;
            };
            let Some(te) = self.expr(&r.cond, Ctx::Const) else {
                continue;
            };
            let Some(te) = self.expect_type(&te, Type::Bool, || "a requirement".to_string()) else {
                continue;
            };
            let value = constant(&te, &self.param_val);
            if let Const::Undefined { trap } = value {
                self.error(
                    Diagnostic::error(
                        Code::UndefinedValue,
                        r.cond.span,
                        format!(
                            "the requirement \"{}\" has no value: it compares a NaN or an infinity",
                            r.message
                        ),
                    )
                    .with_label(undefined_label(trap)),
                );
            }
            if let Const::Value(Value::Bool(false)) = value {
                let mut d = Diagnostic::error(Code::Require, r.cond.span, r.message.clone())
                    .with_label("this requirement fails");
                let mut names = Vec::new();
                te.walk(&mut |x| {
                    if let TExprKind::Param(p) = x.kind {
                        if !names.contains(&p) {
                            names.push(p);
                        }
                    }
                });
                let values: Vec<String> = names
                    .iter()
                    .filter_map(|p| {
                        let v = self.param_val[p.index()]?;
                        Some(format!(
                            "{} = {}",
                            self.params[p.index()].name.name,
                            show_value(v)
                        ))
                    })
                    .collect();
                if !values.is_empty() {
                    d = d.with_note(format!("with {}", values.join(", ")));
                }
                self.error(d);
            }
            out.push(RequireInfo {
                cond: te,
                message: r.message.clone(),
                span: r.span,
            });
        }
        out
    }

    fn report_unused(&mut self) {
        let written = self.names_written();
        let mut found = Vec::new();
        for (name, (decl, span)) in &self.scope {
            let kind = match decl {
                Decl::Param(_) => "parameter",
                Decl::Input(_) => "input",
                Decl::Let(_) => "definition",
                Decl::Guard(_) => "guard",
                _ => continue,
            };
            if name.starts_with('_') || written.contains(name) || self.suggested.contains(name) {
                continue;
            }
            found.push((*span, kind, *name));
        }
        found.sort_by_key(|f| f.0);
        for (span, kind, name) in found {
            self.error(
                Diagnostic::warning(
                    Code::Unused,
                    span,
                    format!("the {kind} `{name}` is never used"),
                )
                .with_help(format!(
                    "remove it, or start its name with `_` to keep it: `_{name}`"
                )),
            );
        }
    }

    // ---- expressions ----------------------------------------------------------------------------

    fn unknown(&mut self, name: &Ident, what: &str) {
        let message = if what.is_empty() {
            format!("there is no `{}` in this automaton", name.name)
        } else {
            format!("there is no {what} named `{}`", name.name)
        };
        let mut d = Diagnostic::error(Code::UnknownName, name.span, message);
        if self.suggestions_left == 0 {
            self.error(d);
            return;
        }
        self.suggestions_left -= 1;
        let outputs: Vec<&'a str> = (self.outputs.iter().copied())
            .map(|o| o.name.name.as_str())
            .collect();
        let candidates: Vec<&'a str> = if what == "output" {
            outputs.clone()
        } else {
            let builtins = ["t", "dwell", "pi"].into_iter();
            self.scope.keys().copied().chain(builtins).collect()
        };
        if let Some(s) = closest(&name.name, candidates.into_iter()) {
            d = d.with_suggestion(s);
            // The suggestion explains why `s` looks unused: it is not reported so.
            self.suggested.insert(s);
        } else if what == "output" {
            // At most ten, so that the message stays short whatever the file.
            let mut listed: Vec<String> = (outputs.iter().take(10))
                .map(|o| format!("`{o}`"))
                .collect();
            if outputs.len() > 10 {
                listed.push(format!("and {} more", outputs.len() - 10));
            }
            d = d.with_help(match outputs.len() {
                0 => "this automaton declares no output: `output NAME: TYPE to PORT`".to_string(),
                1 => format!("the output is {}", listed[0]),
                _ => format!("the outputs are {}", listed.join(", ")),
            });
        }
        self.error(d);
    }

    /// Types `e` in `ctx`. `None` when it has an error (already reported).
    fn expr(&mut self, e: &Expr, ctx: Ctx) -> Option<TExpr> {
        let span = e.span;
        let mk = |kind, ty| Some(TExpr { kind, ty, span });
        match &e.kind {
            ExprKind::Number(x) => mk(TExprKind::Const(Value::Real(*x)), Type::Real),
            ExprKind::Bool(b) => mk(TExprKind::Const(Value::Bool(*b)), Type::Bool),
            ExprKind::Vec2(a, b) => {
                let a = self.expr(a, ctx);
                let b = self.expr(b, ctx);
                let (a, b) = (a?, b?);
                let a = self.expect_type(&a, Type::Real, || "a component of `[x, y]`".to_string());
                let b = self.expect_type(&b, Type::Real, || "a component of `[x, y]`".to_string());
                mk(TExprKind::Vec2(Box::new(a?), Box::new(b?)), Type::Vec2)
            }
            ExprKind::Name(i) => self.name(i, span, ctx),
            ExprKind::Call { func, args } => self.call(func, args, span, ctx),
            ExprKind::Field { base, axis } => {
                let b = self.expr(base, ctx)?;
                if b.ty != Type::Vec2 {
                    self.error(Diagnostic::error(
                        Code::Type,
                        span,
                        format!(
                            "`.{}` applies to a `vec2`, but this is a `{}`",
                            axis_name(*axis),
                            b.ty
                        ),
                    ));
                    return None;
                }
                mk(TExprKind::Field(Box::new(b), *axis), Type::Real)
            }
            ExprKind::Unary { op, operand } => {
                let a = self.expr(operand, ctx)?;
                if crate::ops::unary(*op, a.ty).is_none() {
                    let (sym, wants) = match op {
                        UnaryOp::Neg => ("-", "a `real` or a `vec2`"),
                        UnaryOp::Not => ("not", "a `bool`"),
                    };
                    self.error(
                        Diagnostic::error(
                            Code::Type,
                            span,
                            format!("`{sym}` applies to {wants}, but this is a `{}`", a.ty),
                        )
                        .with_secondary(a.span, format!("a `{}`", a.ty)),
                    );
                    return None;
                }
                let ty = a.ty;
                mk(TExprKind::Unary(*op, Box::new(a)), ty)
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let a = self.expr(lhs, ctx);
                let b = self.expr(rhs, ctx);
                let (a, b) = (a?, b?);
                let ty = self.binary_type(*op, &a, &b, span)?;
                if matches!(op, BinaryOp::Eq | BinaryOp::Ne) && ctx != Ctx::Const {
                    self.error(
                        Diagnostic::warning(
                            Code::ExactEquality,
                            span,
                            format!(
                                "exact `{}` between reals never holds reliably in a sampled run",
                                op.symbol()
                            ),
                        )
                        .with_help(if *op == BinaryOp::Eq {
                            "use a fat comparison: `A == B within D`"
                        } else {
                            "compare with `<` or `>`, or use `not (A == B within D)`"
                        }),
                    );
                }
                mk(TExprKind::Binary(*op, Box::new(a), Box::new(b)), ty)
            }
            ExprKind::Within { lhs, rhs, tol } => {
                let a = self.expr(lhs, ctx);
                let b = self.expr(rhs, ctx);
                let c = self.expr(tol, ctx);
                let (a, b, c) = (a?, b?, c?);
                let mut ok = true;
                for x in [&a, &b, &c] {
                    if x.ty != Type::Real {
                        ok = false;
                        self.error(
                            Diagnostic::error(
                                Code::Type,
                                x.span,
                                format!(
                                    "`A == B within D` compares reals, but this is a `{}`",
                                    x.ty
                                ),
                            )
                            .with_help(if x.ty == Type::Vec2 {
                                "compare distances, e.g. `dist(a, b) == 0 within D`"
                            } else {
                                "all three of A, B and D are reals"
                            }),
                        );
                    }
                }
                if !ok {
                    return None;
                }
                mk(
                    TExprKind::Within(Box::new(a), Box::new(b), Box::new(c)),
                    Type::Bool,
                )
            }
            ExprKind::If { cond, then, els } => self.if_expr(cond, then, els, span, ctx),
        }
    }

    /// Types `if cond then a else b`. Out of line, so that the frame of `expr`, which recurses
    /// once per level of an expression, stays small.
    #[inline(never)]
    fn if_expr(
        &mut self,
        cond: &Expr,
        then: &Expr,
        els: &Expr,
        span: Span,
        ctx: Ctx,
    ) -> Option<TExpr> {
        let c = self.expr(cond, ctx);
        let a = self.expr(then, ctx);
        let b = self.expr(els, ctx);
        let c = c
            .and_then(|c| self.expect_type(&c, Type::Bool, || "the condition of `if`".to_string()));
        let (a, b) = (a?, b?);
        if a.ty != b.ty {
            self.branches_differ(&a, &b);
            return None;
        }
        let ty = a.ty;
        Some(TExpr {
            kind: TExprKind::If(Box::new(c?), Box::new(a), Box::new(b)),
            ty,
            span,
        })
    }

    /// The initial behaviour's name as written, or `BEHAVIOUR` when the file names none.
    fn initial_name(&self) -> &'a str {
        self.file
            .items
            .iter()
            .find_map(|item| match item {
                ast::Item::Initial(x) => Some(x.target.name.as_str()),
                _ => None,
            })
            .unwrap_or("BEHAVIOUR")
    }

    /// The error for an `if` whose branches have two types (out of line, as `if_expr`).
    #[inline(never)]
    #[cold]
    fn branches_differ(&mut self, a: &TExpr, b: &TExpr) {
        self.error(
            Diagnostic::error(
                Code::Type,
                b.span,
                format!(
                    "both branches of `if` must have one type, but `then` gives a `{}` and \
                     `else` a `{}`",
                    a.ty, b.ty
                ),
            )
            .with_secondary(a.span, format!("a `{}`", a.ty))
            .with_label(format!("a `{}`", b.ty))
            .with_note("there is no implicit conversion"),
        );
    }

    fn binary_type(&mut self, op: BinaryOp, a: &TExpr, b: &TExpr, span: Span) -> Option<Type> {
        use Type::*;
        let ty = crate::ops::binary(op, a.ty, b.ty).map(|b| b.ty());
        if ty.is_none() {
            let mut d = Diagnostic::error(
                Code::Type,
                span,
                format!(
                    "`{}` does not apply to a `{}` and a `{}`",
                    op.symbol(),
                    a.ty,
                    b.ty
                ),
            )
            .with_secondary(a.span, format!("a `{}`", a.ty))
            .with_secondary(b.span, format!("a `{}`", b.ty));
            d = match (op, a.ty, b.ty) {
                (BinaryOp::Eq | BinaryOp::Ne, Vec2, Vec2) => d.with_help(
                    "vectors are not compared with `==`; compare `dist(a, b)` with a tolerance",
                ),
                (BinaryOp::Eq | BinaryOp::Ne, Bool, Bool) => {
                    d.with_help("combine conditions with `and`, `or` and `not`")
                }
                (BinaryOp::Mul, Vec2, Vec2) => {
                    d.with_help("for the inner product, write `dot(a, b)`")
                }
                (BinaryOp::Pow, Vec2, _) => {
                    d.with_help("`^` is on reals; for the squared length, write `norm(v)^2`")
                }
                _ => d.with_note("there is no implicit conversion"),
            };
            self.error(d);
        }
        ty
    }

    fn name(&mut self, i: &Ident, span: Span, ctx: Ctx) -> Option<TExpr> {
        let mk = |kind, ty| Some(TExpr { kind, ty, span });
        let declared = self.scope.contains_key(i.name.as_str());
        match i.name.as_str() {
            _ if declared => {}
            "pi" => {
                return mk(
                    TExprKind::Const(Value::Real(std::f64::consts::PI)),
                    Type::Real,
                )
            }
            "t" | "dwell" => {
                if ctx == Ctx::Const {
                    self.error(
                        Diagnostic::error(Code::Context, span, format!("`{}` has no value here", i.name))
                            .with_note("parameters, requirements, ranges and initial values use numbers and parameters only"),
                    );
                    return None;
                }
                let kind = if i.name == "t" {
                    TExprKind::Time
                } else {
                    TExprKind::Dwell
                };
                return mk(kind, Type::Real);
            }
            "entry" => {
                self.error(Diagnostic::error(
                    Code::Context,
                    span,
                    "`entry` takes an expression: `entry(EXPR)`",
                ));
                return None;
            }
            _ => {}
        }
        let Some((decl, decl_span)) = self.scope.get(i.name.as_str()).copied() else {
            if Func::from_name(&i.name).is_some() {
                self.error(Diagnostic::error(
                    Code::Type,
                    span,
                    format!("`{}` is a function; call it: `{}(...)`", i.name, i.name),
                ));
            } else {
                self.unknown(i, "");
            }
            return None;
        };
        if ctx == Ctx::Const && !matches!(decl, Decl::Param(_)) {
            let mut d = Diagnostic::error(
                Code::Context,
                span,
                format!("`{}` is {}; only parameters can be used here", i.name, decl.what()),
            )
            .with_secondary(decl_span, "declared here")
            .with_note("parameters, requirements, ranges and initial values use numbers and parameters only");
            if let Some(var) = self.initial_of {
                d = d.with_help(format!(
                    "set a value read at the start in the initial resets, which run at t = 0 \
                     after the first sensing: `initial {} do {var} := ...`",
                    self.initial_name()
                ));
            }
            self.error(d);
            return None;
        }
        match decl {
            Decl::Param(k) => {
                let ty = self.param_ty[k]?;
                mk(TExprKind::Param(ParamId(k as u32)), ty)
            }
            Decl::Input(k) => mk(TExprKind::Input(InputId(k as u32)), self.inputs[k].ty.ty),
            Decl::Var(k) => mk(TExprKind::Var(VarId(k as u32)), self.vars[k].ty.ty),
            Decl::Let(k) => {
                let (id, ty) = self.let_id[k]?;
                mk(TExprKind::Let(id), ty)
            }
            Decl::Guard(k) => {
                let (id, ty) = self.guard_id[k]?;
                mk(TExprKind::Guard(id), ty)
            }
            Decl::Output(_) => {
                self.error(
                    Diagnostic::error(
                        Code::Context,
                        span,
                        format!("`{}` is an output; outputs are written, not read", i.name),
                    )
                    .with_secondary(decl_span, "declared here")
                    .with_help("name the value with `let` and use that in both places"),
                );
                None
            }
            Decl::Behaviour(_) => {
                self.error(
                    Diagnostic::error(
                        Code::Context,
                        span,
                        format!("`{}` is a behaviour, not a value", i.name),
                    )
                    .with_secondary(decl_span, "declared here"),
                );
                None
            }
        }
    }

    fn call(&mut self, func: &Ident, args: &[Expr], span: Span, ctx: Ctx) -> Option<TExpr> {
        if let Some((d, decl_span)) = self.scope.get(func.name.as_str()).copied() {
            for a in args {
                self.expr(a, ctx);
            }
            let mut diag = Diagnostic::error(
                Code::Type,
                func.span,
                format!("`{}` is {}, not a function", func.name, d.what()),
            )
            .with_secondary(decl_span, "declared here");
            if builtin_kind(&func.name).is_some() {
                diag = diag.with_note(format!(
                    "this declaration shadows the built-in `{}`; rename it to call the built-in",
                    func.name
                ));
            }
            self.error(diag);
            return None;
        }
        if func.name == "entry" {
            let why = match ctx {
                Ctx::Const => Some(
                    "parameters, requirements, ranges and initial values are not taken at an entry",
                ),
                Ctx::Initial => Some("the resets of `initial` run before any behaviour is entered"),
                Ctx::Run if self.in_entry => {
                    Some("`entry(entry(x))` is `entry(x)`: the value is taken once")
                }
                Ctx::Run => None,
            };
            if let Some(why) = why {
                self.error(
                    Diagnostic::error(Code::Context, func.span, "`entry(...)` has no meaning here")
                        .with_note(why),
                );
                return None;
            }
            if args.len() != 1 {
                self.error(Diagnostic::error(
                    Code::Type,
                    span,
                    format!(
                        "`entry` takes 1 argument but {} {} given",
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                ));
                return None;
            }
            self.in_entry = true;
            let inner = self.expr(&args[0], ctx);
            self.in_entry = false;
            let inner = inner?;
            let ty = inner.ty;
            let id = EntryId(self.entries.len() as u32);
            self.entries.push(EntryInfo { expr: inner, span });
            return Some(TExpr {
                kind: TExprKind::Entry(id),
                ty,
                span,
            });
        }
        let Some(f) = Func::from_name(&func.name) else {
            for a in args {
                self.expr(a, ctx);
            }
            let mut d = Diagnostic::error(
                Code::UnknownName,
                func.span,
                format!("there is no function named `{}`", func.name),
            );
            let names = Func::ALL.iter().map(|f| f.name()).chain(["entry"]);
            if let Some(s) = closest(&func.name, names) {
                d = d.with_suggestion(s);
            }
            self.error(d);
            return None;
        };
        let typed: Vec<Option<TExpr>> = args.iter().map(|a| self.expr(a, ctx)).collect();
        let (params, ret) = f.signature();
        if args.len() != params.len() {
            self.error(
                Diagnostic::error(
                    Code::Type,
                    span,
                    format!(
                        "`{}` takes {} argument{} but {} {} given",
                        f.name(),
                        params.len(),
                        if params.len() == 1 { "" } else { "s" },
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                )
                .with_note(format!("`{}`", signature_text(f))),
            );
            return None;
        }
        let mut ok = true;
        let mut out = Vec::with_capacity(args.len());
        for (i, (te, want)) in typed.into_iter().zip(params).enumerate() {
            let Some(te) = te else {
                ok = false;
                continue;
            };
            if te.ty != *want {
                ok = false;
                self.error(
                    Diagnostic::error(
                        Code::Type,
                        te.span,
                        format!(
                            "argument {} of `{}` must be a `{want}`, but this is a `{}`",
                            i + 1,
                            f.name(),
                            te.ty
                        ),
                    )
                    .with_note(format!("`{}`", signature_text(f))),
                );
            }
            out.push(te);
        }
        if !ok {
            return None;
        }
        Some(TExpr {
            kind: TExprKind::Call(f, out),
            ty: ret,
            span,
        })
    }
}

/// A path `first, ..., x` inside the cycle `members` (sorted, `first = members[0]`) whose last
/// node depends on `first` again.
fn cycle_path(deps: &[Vec<usize>], members: &[usize]) -> Vec<usize> {
    let first = members[0];
    let mut prev: HashMap<usize, usize> = HashMap::new();
    let mut queue = std::collections::VecDeque::from([first]);
    while let Some(n) = queue.pop_front() {
        for &d in &deps[n] {
            if d == first {
                let mut path = vec![n];
                let mut cur = n;
                while cur != first {
                    cur = prev[&cur];
                    path.push(cur);
                }
                path.reverse();
                return path;
            }
            if members.binary_search(&d).is_ok() && !prev.contains_key(&d) && d != first {
                prev.insert(d, n);
                queue.push_back(d);
            }
        }
    }
    members.to_vec()
}

fn range_exprs(r: &ast::RangeSpec) -> impl Iterator<Item = &Expr> {
    let v: Vec<&Expr> = match r {
        ast::RangeSpec::Scalar { lo, hi, .. } => vec![lo, hi],
        ast::RangeSpec::Vec2 { x, y, .. } => vec![&x.0, &x.1, &y.0, &y.1],
    };
    v.into_iter()
}

fn signature_text(f: Func) -> String {
    let (params, ret) = f.signature();
    let ps: Vec<String> = params.iter().map(|t| t.to_string()).collect();
    format!("{}({}) -> {ret}", f.name(), ps.join(", "))
}

fn axis_name(a: ast::Axis) -> &'static str {
    match a {
        ast::Axis::X => "x",
        ast::Axis::Y => "y",
    }
}

/// The label of an undefined constant: NaN or infinite, or a comparison of such (which would
/// stop a run, `docs/semantics.md`).
fn undefined_label(trap: bool) -> &'static str {
    if trap {
        "this compares a NaN or an infinity"
    } else {
        "this is NaN or infinite"
    }
}

fn show_value(v: Value) -> String {
    match v {
        Value::Real(x) => format!("{x}"),
        Value::Vec2([x, y]) => format!("[{x}, {y}]"),
        Value::Bool(b) => format!("{b}"),
    }
}

fn placeholder(ty: Type, span: Span) -> TExpr {
    let v = match ty {
        Type::Real => Value::Real(0.0),
        Type::Vec2 => Value::Vec2([0.0, 0.0]),
        Type::Bool => Value::Bool(false),
    };
    TExpr {
        kind: TExprKind::Const(v),
        ty,
        span,
    }
}
