//! Constant evaluation: the value of an expression over parameters only (parameter values,
//! `require`s and ranges). The executor has its own evaluator; this one serves `sema`.

use super::model::{Func, TExpr, TExprKind, Value};
use crate::syntax::ast::{Axis, BinaryOp, UnaryOp};

/// Evaluates `e`, reading parameter values from `params`. `None` when `e` uses anything but
/// constants and parameters, or a parameter it uses has no value.
pub fn eval_const(e: &TExpr, params: &[Option<Value>]) -> Option<Value> {
    use Value::*;
    Some(match &e.kind {
        TExprKind::Const(v) => *v,
        TExprKind::Param(p) => params.get(p.index()).copied().flatten()?,
        TExprKind::Vec2(a, b) => Vec2([real(a, params)?, real(b, params)?]),
        TExprKind::Field(a, axis) => {
            let v = vec2(a, params)?;
            Real(match axis {
                Axis::X => v[0],
                Axis::Y => v[1],
            })
        }
        TExprKind::Unary(UnaryOp::Neg, a) => match eval_const(a, params)? {
            Real(x) => Real(-x),
            Vec2([x, y]) => Vec2([-x, -y]),
            Bool(_) => return None,
        },
        TExprKind::Unary(UnaryOp::Not, a) => Bool(!boolean(a, params)?),
        TExprKind::Binary(op, a, b) => binary(*op, a, b, params)?,
        TExprKind::Within(a, b, tol) => {
            Bool((real(a, params)? - real(b, params)?).abs() < real(tol, params)?)
        }
        TExprKind::Call(f, args) => {
            let vals: Option<Vec<Value>> = args.iter().map(|a| eval_const(a, params)).collect();
            call(*f, &vals?)?
        }
        TExprKind::Input(_)
        | TExprKind::Var(_)
        | TExprKind::Let(_)
        | TExprKind::Guard(_)
        | TExprKind::Time
        | TExprKind::Dwell
        | TExprKind::Entry(_) => return None,
    })
}

fn real(e: &TExpr, params: &[Option<Value>]) -> Option<f64> {
    match eval_const(e, params)? {
        Value::Real(x) => Some(x),
        _ => None,
    }
}

fn vec2(e: &TExpr, params: &[Option<Value>]) -> Option<[f64; 2]> {
    match eval_const(e, params)? {
        Value::Vec2(v) => Some(v),
        _ => None,
    }
}

fn boolean(e: &TExpr, params: &[Option<Value>]) -> Option<bool> {
    match eval_const(e, params)? {
        Value::Bool(b) => Some(b),
        _ => None,
    }
}

fn binary(op: BinaryOp, a: &TExpr, b: &TExpr, params: &[Option<Value>]) -> Option<Value> {
    use Value::*;
    // `and` and `or` stop early, as at run time.
    match op {
        BinaryOp::And => return Some(Bool(boolean(a, params)? && boolean(b, params)?)),
        BinaryOp::Or => return Some(Bool(boolean(a, params)? || boolean(b, params)?)),
        _ => {}
    }
    let (x, y) = (eval_const(a, params)?, eval_const(b, params)?);
    Some(match (op, x, y) {
        (BinaryOp::Lt, Real(x), Real(y)) => Bool(x < y),
        (BinaryOp::Le, Real(x), Real(y)) => Bool(x <= y),
        (BinaryOp::Gt, Real(x), Real(y)) => Bool(x > y),
        (BinaryOp::Ge, Real(x), Real(y)) => Bool(x >= y),
        (BinaryOp::Eq, Real(x), Real(y)) => Bool(x == y),
        (BinaryOp::Ne, Real(x), Real(y)) => Bool(x != y),
        (BinaryOp::Add, Real(x), Real(y)) => Real(x + y),
        (BinaryOp::Sub, Real(x), Real(y)) => Real(x - y),
        (BinaryOp::Mul, Real(x), Real(y)) => Real(x * y),
        (BinaryOp::Div, Real(x), Real(y)) => Real(x / y),
        (BinaryOp::Pow, Real(x), Real(y)) => Real(x.powf(y)),
        (BinaryOp::Add, Vec2(u), Vec2(v)) => Vec2([u[0] + v[0], u[1] + v[1]]),
        (BinaryOp::Sub, Vec2(u), Vec2(v)) => Vec2([u[0] - v[0], u[1] - v[1]]),
        (BinaryOp::Mul, Real(k), Vec2(v)) | (BinaryOp::Mul, Vec2(v), Real(k)) => {
            Vec2([k * v[0], k * v[1]])
        }
        (BinaryOp::Div, Vec2(v), Real(k)) => Vec2([v[0] / k, v[1] / k]),
        _ => return None,
    })
}

/// A built-in function on values (the semantics of LANGUAGE.md).
pub fn call(f: Func, args: &[Value]) -> Option<Value> {
    use Value::*;
    let r = |i: usize| match args.get(i) {
        Some(Real(x)) => Some(*x),
        _ => None,
    };
    let v = |i: usize| match args.get(i) {
        Some(Vec2(x)) => Some(*x),
        _ => None,
    };
    Some(match f {
        Func::Abs => Real(r(0)?.abs()),
        Func::Sqrt => Real(r(0)?.sqrt()),
        Func::Exp => Real(r(0)?.exp()),
        Func::Ln => Real(r(0)?.ln()),
        Func::Sin => Real(r(0)?.sin()),
        Func::Cos => Real(r(0)?.cos()),
        Func::Tan => Real(r(0)?.tan()),
        Func::Atan2 => Real(r(0)?.atan2(r(1)?)),
        Func::Min => Real(r(0)?.min(r(1)?)),
        Func::Max => Real(r(0)?.max(r(1)?)),
        Func::Clamp => Real(r(0)?.max(r(1)?).min(r(2)?)),
        Func::Sign => {
            let x = r(0)?;
            Real(if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            })
        }
        Func::Norm => Real(v(0)?[0].hypot(v(0)?[1])),
        Func::Dot => {
            let (a, b) = (v(0)?, v(1)?);
            Real(a[0] * b[0] + a[1] * b[1])
        }
        Func::Cross => {
            let (a, b) = (v(0)?, v(1)?);
            Real(a[0] * b[1] - a[1] * b[0])
        }
        Func::Dist => {
            let (a, b) = (v(0)?, v(1)?);
            Real((a[0] - b[0]).hypot(a[1] - b[1]))
        }
        Func::Unit => {
            let a = v(0)?;
            let n = a[0].hypot(a[1]);
            Vec2([a[0] / n, a[1] / n])
        }
        Func::Angle => {
            let a = v(0)?;
            Real(a[1].atan2(a[0]))
        }
        Func::Rotate => {
            let (a, th) = (v(0)?, r(1)?);
            let (s, c) = th.sin_cos();
            Vec2([c * a[0] - s * a[1], s * a[0] + c * a[1]])
        }
    })
}
