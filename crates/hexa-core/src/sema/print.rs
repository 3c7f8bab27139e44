//! Printing a typed expression back as `.ha` text, with the model's names and the fewest
//! parentheses the precedence table allows (graph labels, findings, traces).

use super::model::{Model, TExpr, TExprKind, Value};
use hexa_syntax::ast::{Axis, BinaryOp, UnaryOp};
use std::fmt::Write;

/// The binding level of the table of `docs/language.md` (1 loosest, 9 tightest; 0 for `if`).
fn level(e: &TExpr) -> u8 {
    match &e.kind {
        TExprKind::Binary(op, ..) => match op {
            BinaryOp::Or => 1,
            BinaryOp::And => 2,
            BinaryOp::Lt
            | BinaryOp::Le
            | BinaryOp::Gt
            | BinaryOp::Ge
            | BinaryOp::Eq
            | BinaryOp::Ne => 4,
            BinaryOp::Add | BinaryOp::Sub => 5,
            BinaryOp::Mul | BinaryOp::Div => 6,
            BinaryOp::Pow => 8,
        },
        TExprKind::Within(..) => 4,
        // Its last branch reaches as far right as it can: bracketed wherever it is an operand.
        TExprKind::If(..) => 0,
        TExprKind::Unary(UnaryOp::Not, _) => 3,
        TExprKind::Unary(UnaryOp::Neg, _) => 7,
        TExprKind::Const(Value::Real(x)) if *x < 0.0 => 7,
        _ => 9,
    }
}

/// `x` as text: `pi` for π unless the file declares a `pi` of its own.
fn number(x: f64, pi_declared: bool) -> String {
    if x == std::f64::consts::PI && !pi_declared {
        "pi".to_string()
    } else {
        format!("{x}")
    }
}

impl Model {
    /// Whether the file declares `name` (which may shadow a built-in).
    pub fn declares(&self, name: &str) -> bool {
        let names = (self.params.iter().map(|x| x.name.as_str()))
            .chain(self.inputs.iter().map(|x| x.name.as_str()))
            .chain(self.outputs.iter().map(|x| x.name.as_str()))
            .chain(self.vars.iter().map(|x| x.name.as_str()))
            .chain(self.lets.iter().map(|x| x.name.as_str()))
            .chain(self.guards.iter().map(|x| x.name.as_str()))
            .chain(self.behaviours.iter().map(|x| x.name.as_str()));
        names.into_iter().any(|n| n == name)
    }

    /// `e` as `.ha` text; names (of definitions and named guards too) are printed, not expanded.
    pub fn expr_text(&self, e: &TExpr) -> String {
        let mut out = String::new();
        self.write_expr(e, &mut out);
        out
    }

    fn write_child(&self, e: &TExpr, min: u8, out: &mut String) {
        if level(e) < min {
            out.push('(');
            self.write_expr(e, out);
            out.push(')');
        } else {
            self.write_expr(e, out);
        }
    }

    fn write_expr(&self, e: &TExpr, out: &mut String) {
        match &e.kind {
            TExprKind::Const(Value::Real(x)) => out.push_str(&number(*x, self.declares("pi"))),
            TExprKind::Const(Value::Bool(b)) => out.push_str(if *b { "true" } else { "false" }),
            TExprKind::Const(Value::Vec2([x, y])) => {
                let pi = self.declares("pi");
                let _ = write!(out, "[{}, {}]", number(*x, pi), number(*y, pi));
            }
            TExprKind::Param(p) => out.push_str(&self.params[p.index()].name),
            TExprKind::Input(i) => out.push_str(&self.inputs[i.index()].name),
            TExprKind::Var(v) => out.push_str(&self.vars[v.index()].name),
            TExprKind::Let(l) => out.push_str(&self.lets[l.index()].name),
            TExprKind::Guard(g) => out.push_str(&self.guards[g.index()].name),
            TExprKind::Time => out.push('t'),
            TExprKind::Dwell => out.push_str("dwell"),
            TExprKind::Entry(id) => {
                out.push_str("entry(");
                self.write_expr(&self.entries[id.index()].expr, out);
                out.push(')');
            }
            TExprKind::Vec2(a, b) => {
                out.push('[');
                self.write_expr(a, out);
                out.push_str(", ");
                self.write_expr(b, out);
                out.push(']');
            }
            TExprKind::Field(a, axis) => {
                self.write_child(a, 9, out);
                out.push_str(match axis {
                    Axis::X => ".x",
                    Axis::Y => ".y",
                });
            }
            TExprKind::Unary(UnaryOp::Neg, a) => {
                out.push('-');
                self.write_child(a, 8, out);
            }
            TExprKind::Unary(UnaryOp::Not, a) => {
                out.push_str("not ");
                self.write_child(a, 3, out);
            }
            TExprKind::Binary(op, a, b) => {
                let l = level(e);
                // Left-associative except `^`; comparisons do not chain.
                let (lmin, rmin) = match op {
                    BinaryOp::Pow => (9, 7),
                    BinaryOp::Lt
                    | BinaryOp::Le
                    | BinaryOp::Gt
                    | BinaryOp::Ge
                    | BinaryOp::Eq
                    | BinaryOp::Ne => (5, 5),
                    _ => (l, l + 1),
                };
                self.write_child(a, lmin, out);
                let _ = write!(out, " {} ", op.symbol());
                self.write_child(b, rmin, out);
            }
            TExprKind::Within(a, b, c) => {
                self.write_child(a, 5, out);
                out.push_str(" == ");
                self.write_child(b, 5, out);
                out.push_str(" within ");
                self.write_child(c, 5, out);
            }
            TExprKind::If(c, a, b) => {
                out.push_str("if ");
                self.write_expr(c, out);
                out.push_str(" then ");
                self.write_expr(a, out);
                out.push_str(" else ");
                self.write_expr(b, out);
            }
            TExprKind::Call(f, args) => {
                out.push_str(f.name());
                out.push('(');
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    self.write_expr(a, out);
                }
                out.push(')');
            }
        }
    }
}
