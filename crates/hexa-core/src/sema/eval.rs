//! Evaluation of an expression on values: over parameters only (constant evaluation: parameter
//! values, `require`s and ranges), or at a run's state (`eval_with`, for `hexa run --record`). Each operator and function is the machine's op, run on the constants
//! (`model::fold_value`, `crate::ops`), so a constant has the value a run would compute; where the
//! machine would trap (a comparison of a NaN), there is no value.

use super::model::{fold_value, Func, TExpr, TExprKind, Value};
use crate::ops::{self, Binary, Op};
use hexa_syntax::ast::{Axis, BinaryOp, Type, UnaryOp};

/// Evaluates `e`, reading parameter values from `params`. `None` when `e` uses anything but
/// constants and parameters, a parameter it uses has no value, or its value is undefined where
/// the machine would trap ([`undefined`] tells these apart).
pub fn eval_const(e: &TExpr, params: &[Option<Value>]) -> Option<Value> {
    eval_with(e, &|x: &TExpr| match &x.kind {
        TExprKind::Param(p) => params.get(p.index()).copied().flatten(),
        _ => None,
    })
}

/// Evaluates `e` with the machine's ops, asking `leaf` for the value of every name (a
/// parameter, input, variable, `let`, guard, `t`, `dwell` or `entry(...)`): a caller that
/// knows a run's state evaluates any expression of the model at it. `None` where `leaf` has no
/// value or the machine would trap.
pub fn eval_with(e: &TExpr, leaf: &dyn Fn(&TExpr) -> Option<Value>) -> Option<Value> {
    use Value::*;
    Some(match &e.kind {
        TExprKind::Const(v) => *v,
        TExprKind::Vec2(a, b) => Vec2([real(a, leaf)?, real(b, leaf)?]),
        TExprKind::Field(a, axis) => {
            let v = vec2(a, leaf)?;
            Real(match axis {
                Axis::X => v[0],
                Axis::Y => v[1],
            })
        }
        TExprKind::Unary(op, a) => unary(*op, eval_with(a, leaf)?)?,
        TExprKind::Binary(op, a, b) => binary(*op, a, b, leaf)?,
        TExprKind::Within(a, b, tol) => within(
            eval_with(a, leaf)?,
            eval_with(b, leaf)?,
            eval_with(tol, leaf)?,
        )?,
        // Only the branch the condition picks, as at run time.
        TExprKind::If(c, a, b) => {
            if boolean(c, leaf)? {
                eval_with(a, leaf)?
            } else {
                eval_with(b, leaf)?
            }
        }
        TExprKind::Call(f, args) => {
            let vals: Option<Vec<Value>> = args.iter().map(|a| eval_with(a, leaf)).collect();
            call(*f, &vals?)?
        }
        TExprKind::Param(_)
        | TExprKind::Input(_)
        | TExprKind::Var(_)
        | TExprKind::Let(_)
        | TExprKind::Guard(_)
        | TExprKind::Time
        | TExprKind::Dwell
        | TExprKind::Entry(_) => leaf(e)?,
    })
}

/// What constant evaluation made of an expression.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Const {
    /// A finite value.
    Value(Value),
    /// No finite value: NaN or infinite (`trap: false`), or the machine would trap computing it
    /// (a comparison of a NaN or an infinity: `trap: true`).
    Undefined { trap: bool },
    /// It reads something that is not a constant, or a parameter that has no value.
    NotConstant,
}

/// Evaluates a constant expression (parameters, `require`s, ranges, initial values) and says
/// whether its value is defined.
pub fn constant(e: &TExpr, params: &[Option<Value>]) -> Const {
    if let Some(v) = eval_const(e, params) {
        return if finite(v) {
            Const::Value(v)
        } else {
            Const::Undefined { trap: false }
        };
    }
    // Constant: every leaf is a number or a parameter with a value (no input, variable, `t`,
    // `dwell`, `entry` or definition).
    let mut known = true;
    e.walk(&mut |x| match &x.kind {
        TExprKind::Param(p) => known &= params.get(p.index()).copied().flatten().is_some(),
        TExprKind::Const(_) | TExprKind::Vec2(..) | TExprKind::Field(..) => {}
        TExprKind::Unary(..) | TExprKind::Binary(..) | TExprKind::Within(..) => {}
        TExprKind::If(..) => {}
        TExprKind::Call(..) => {}
        _ => known = false,
    });
    if known {
        Const::Undefined { trap: true }
    } else {
        Const::NotConstant
    }
}

/// Whether every number of the value is finite.
pub fn finite(v: Value) -> bool {
    match v {
        Value::Real(x) => x.is_finite(),
        Value::Vec2([x, y]) => x.is_finite() && y.is_finite(),
        Value::Bool(_) => true,
    }
}

/// What names evaluate to ([`eval_with`]).
type Leaf<'a> = &'a dyn Fn(&TExpr) -> Option<Value>;

fn real(e: &TExpr, leaf: Leaf<'_>) -> Option<f64> {
    match eval_with(e, leaf)? {
        Value::Real(x) => Some(x),
        _ => None,
    }
}

fn vec2(e: &TExpr, leaf: Leaf<'_>) -> Option<[f64; 2]> {
    match eval_with(e, leaf)? {
        Value::Vec2(v) => Some(v),
        _ => None,
    }
}

fn boolean(e: &TExpr, leaf: Leaf<'_>) -> Option<bool> {
    match eval_with(e, leaf)? {
        Value::Bool(b) => Some(b),
        _ => None,
    }
}

fn binary(op: BinaryOp, a: &TExpr, b: &TExpr, leaf: Leaf<'_>) -> Option<Value> {
    use Value::*;
    // `and` and `or` stop early, as at run time.
    match op {
        BinaryOp::And => return Some(Bool(boolean(a, leaf)? && boolean(b, leaf)?)),
        BinaryOp::Or => return Some(Bool(boolean(a, leaf)? || boolean(b, leaf)?)),
        _ => {}
    }
    let (x, y) = (eval_with(a, leaf)?, eval_with(b, leaf)?);
    match ops::binary(op, x.ty(), y.ty())? {
        Binary::Arith { kind, swap, ty } => {
            let args = if swap { [y, x] } else { [x, y] };
            fold_value(|d, s| kind.make(d, s, &[]), &args, ty)
        }
        Binary::Compare(cmp) => fold_value(
            |d, s| Op::Compare(d, s[0], s[1], cmp, 0.0, 0),
            &[x, y],
            Type::Bool,
        ),
        Binary::Logic => None,
    }
}

fn unary(op: UnaryOp, x: Value) -> Option<Value> {
    let make = ops::unary(op, x.ty())?;
    fold_value(|d, s| make(d, s[0]), &[x], x.ty())
}

fn within(a: Value, b: Value, tol: Value) -> Option<Value> {
    let make = |d, s: &[u32]| Op::Within(d, s[0], s[1], s[2], 0);
    fold_value(make, &[a, b, tol], Type::Bool)
}

/// A built-in function on values: its op (docs/language.md, `docs/semantics.md`).
pub fn call(f: Func, args: &[Value]) -> Option<Value> {
    let (params, ret) = f.signature();
    let typed = args.len() == params.len() && args.iter().zip(params).all(|(a, t)| a.ty() == *t);
    if !typed {
        return None;
    }
    fold_value(|d, s| f.kind().make(d, s, &[]), args, ret)
}
