//! The builders: one `build_<rule>` per grammar rule, turning pest pairs into the typed tree of
//! `ast`. Spans are shifted by `base`, the offset of the parsed slice in the file. Operator chains
//! are built with loops, and every expression node carries its depth so that a tree deeper than
//! `MAX_EXPR_DEPTH` is refused here with its own message instead of growing further.

use super::ast::*;
use super::grammar::Rule;
use super::MAX_EXPR_DEPTH;
use hexa_diag::{Code, Diagnostic};
use pest::iterators::Pair;

type P<'i> = Pair<'i, Rule>;
/// A builder's result: the node, or the (boxed, to keep results small) syntax error.
type Res<T> = Result<T, Box<Diagnostic>>;

/// An expression with the depth of its tree.
struct Built {
    expr: Expr,
    depth: u32,
}

/// The span of a pair, without the blanks and comments pest lets a rule end with (a rule ending
/// in `x?` or `x*` keeps the blanks skipped before the absent `x`).
fn span_of(pair: &P<'_>, base: usize) -> Span {
    let s = pair.as_span();
    let len = content_len(pair.as_str());
    Span::new(base + s.start(), base + s.start() + len)
}

/// The length of `text` without trailing blanks and `//` comments.
fn content_len(text: &str) -> usize {
    let mut t = text.trim_end();
    loop {
        let line_start = t.rfind('\n').map_or(0, |i| i + 1);
        let line = &t[line_start..];
        match comment_start(line) {
            Some(c) => t = t[..line_start + c].trim_end(),
            None => return t.len(),
        }
    }
}

/// Where a `//` comment starts in `line`, outside string literals.
fn comment_start(line: &str) -> Option<usize> {
    let bytes = line.as_bytes();
    let mut in_string = false;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'\\' if in_string => i += 1,
            b'"' => in_string = !in_string,
            b'/' if !in_string && bytes.get(i + 1) == Some(&b'/') => return Some(i),
            _ => {}
        }
        i += 1;
    }
    None
}

fn node(kind: ExprKind, span: Span, depth: u32) -> Res<Built> {
    if depth > MAX_EXPR_DEPTH {
        return Err(Box::new(
            Diagnostic::error(
                Code::Syntax,
                span,
                format!("this expression nests more than {MAX_EXPR_DEPTH} levels deep"),
            )
            .with_note(
                "every operator and call is a level, and so is each step of a chain such as \
                 `a + b + c`",
            )
            .with_help("name parts of it with `let`"),
        ));
    }
    Ok(Built {
        expr: Expr { kind, span },
        depth,
    })
}

/// The children of a pair that carry meaning (punctuation rules dropped).
fn parts<'i>(pair: P<'i>) -> impl Iterator<Item = P<'i>> {
    pair.into_inner().filter(|p| {
        !matches!(
            p.as_rule(),
            Rule::equals
                | Rule::colon
                | Rule::comma
                | Rule::arrow
                | Rule::walrus
                | Rule::lbrace
                | Rule::rbrace
                | Rule::lparen
                | Rule::rparen
                | Rule::lbracket
                | Rule::rbracket
                | Rule::kw_param
                | Rule::kw_require
                | Rule::kw_input
                | Rule::kw_output
                | Rule::kw_var
                | Rule::kw_let
                | Rule::kw_guard
                | Rule::kw_behaviour
                | Rule::kw_initial
                | Rule::kw_when
                | Rule::kw_do
                | Rule::kw_der
                | Rule::kw_invariant
                | Rule::kw_from
                | Rule::kw_to
                | Rule::kw_in
                | Rule::kw_within
                | Rule::kw_allow
                | Rule::kw_if
                | Rule::kw_then
                | Rule::kw_else
                | Rule::EOI
        )
    })
}

fn next<'i>(it: &mut impl Iterator<Item = P<'i>>) -> P<'i> {
    it.next().expect("the grammar guarantees this part")
}

pub(super) fn build_ident(pair: P<'_>, base: usize) -> Ident {
    Ident {
        name: pair.as_str().to_string(),
        span: span_of(&pair, base),
    }
}

pub(super) fn build_item(pair: P<'_>, base: usize) -> Res<Item> {
    Ok(match pair.as_rule() {
        Rule::param_item => Item::Param(build_param_item(pair, base)?),
        Rule::require_item => Item::Require(build_require_item(pair, base)?),
        Rule::input_item => Item::Input(build_input_item(pair, base)?),
        Rule::output_item => Item::Output(build_output_item(pair, base)?),
        Rule::var_item => Item::Var(build_var_item(pair, base)?),
        Rule::let_item => Item::Let(build_let_item(pair, base)?),
        Rule::guard_item => Item::Guard(build_guard_item(pair, base)?),
        Rule::behaviour_item => Item::Behaviour(build_behaviour_item(pair, base)?),
        Rule::initial_item => Item::Initial(build_initial_item(pair, base)?),
        Rule::edge_item => Item::Edge(build_edge_item(pair, base)?),
        r => unreachable!("not an item: {r:?}"),
    })
}

fn build_type_name(pair: P<'_>, base: usize) -> TypeAnn {
    let ty = match pair.as_str() {
        "real" => Type::Real,
        "vec2" => Type::Vec2,
        _ => Type::Bool,
    };
    TypeAnn {
        ty,
        span: span_of(&pair, base),
    }
}

fn build_port(pair: P<'_>, base: usize) -> PortRef {
    PortRef {
        path: pair.as_str().to_string(),
        span: span_of(&pair, base),
    }
}

fn build_param_item(pair: P<'_>, base: usize) -> Res<Param> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let name = build_ident(next(&mut it), base);
    let mut p = next(&mut it);
    let ty = if p.as_rule() == Rule::type_name {
        let t = build_type_name(p, base);
        p = next(&mut it);
        Some(t)
    } else {
        None
    };
    Ok(Param {
        name,
        ty,
        value: build_expr(p, base)?.expr,
        span,
    })
}

fn build_string(pair: P<'_>) -> String {
    let body = pair.into_inner().next().map_or("", |p| p.as_str());
    let mut out = String::with_capacity(body.len());
    let mut chars = body.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            if let Some(e) = chars.next() {
                out.push(e);
            }
        } else {
            out.push(c);
        }
    }
    out
}

fn build_require_item(pair: P<'_>, base: usize) -> Res<Require> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let cond = build_expr(next(&mut it), base)?.expr;
    let message = build_string(next(&mut it));
    Ok(Require {
        cond,
        message,
        span,
    })
}

fn build_input_item(pair: P<'_>, base: usize) -> Res<Input> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let name = build_ident(next(&mut it), base);
    let ty = build_type_name(next(&mut it), base);
    let port = build_port(next(&mut it), base);
    let range = it.next().map(|p| build_range(p, base)).transpose()?;
    Ok(Input {
        name,
        ty,
        port,
        range,
        span,
    })
}

fn build_output_item(pair: P<'_>, base: usize) -> Res<Output> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let name = build_ident(next(&mut it), base);
    let ty = build_type_name(next(&mut it), base);
    let port = build_port(next(&mut it), base);
    let default = it
        .next()
        .map(|p| build_expr(p, base).map(|b| b.expr))
        .transpose()?;
    Ok(Output {
        name,
        ty,
        port,
        default,
        span,
    })
}

fn build_var_item(pair: P<'_>, base: usize) -> Res<Var> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let name = build_ident(next(&mut it), base);
    let ty = build_type_name(next(&mut it), base);
    let init = build_expr(next(&mut it), base)?.expr;
    let range = it.next().map(|p| build_range(p, base)).transpose()?;
    Ok(Var {
        name,
        ty,
        init,
        range,
        span,
    })
}

fn build_range(pair: P<'_>, base: usize) -> Res<RangeSpec> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let first = build_interval(next(&mut it), base)?;
    Ok(match it.next() {
        None => RangeSpec::Scalar {
            lo: first.0,
            hi: first.1,
            span,
        },
        Some(second) => RangeSpec::Vec2 {
            x: first,
            y: build_interval(second, base)?,
            span,
        },
    })
}

fn build_interval(pair: P<'_>, base: usize) -> Res<(Expr, Expr)> {
    let mut it = parts(pair);
    let lo = build_expr(next(&mut it), base)?.expr;
    let hi = build_expr(next(&mut it), base)?.expr;
    Ok((lo, hi))
}

fn build_let_item(pair: P<'_>, base: usize) -> Res<Let> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let name = build_ident(next(&mut it), base);
    let value = build_expr(next(&mut it), base)?.expr;
    Ok(Let { name, value, span })
}

fn build_guard_item(pair: P<'_>, base: usize) -> Res<GuardDef> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let name = build_ident(next(&mut it), base);
    let value = build_expr(next(&mut it), base)?.expr;
    Ok(GuardDef { name, value, span })
}

fn build_behaviour_item(pair: P<'_>, base: usize) -> Res<Behaviour> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let name = build_ident(next(&mut it), base);
    let mut lines = Vec::new();
    for p in it {
        lines.push(match p.as_rule() {
            Rule::der_line => build_der_line(p, base)?,
            Rule::invariant_line => build_invariant_line(p, base)?,
            _ => build_set_line(p, base)?,
        });
    }
    Ok(Behaviour { name, lines, span })
}

fn build_der_line(pair: P<'_>, base: usize) -> Res<BehaviourLine> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let var = build_ident(next(&mut it), base);
    let value = build_expr(next(&mut it), base)?.expr;
    Ok(BehaviourLine::Der { var, value, span })
}

fn build_invariant_line(pair: P<'_>, base: usize) -> Res<BehaviourLine> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let cond = build_expr(next(&mut it), base)?.expr;
    Ok(BehaviourLine::Invariant { cond, span })
}

fn build_set_line(pair: P<'_>, base: usize) -> Res<BehaviourLine> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let output = build_ident(next(&mut it), base);
    let value = build_expr(next(&mut it), base)?.expr;
    Ok(BehaviourLine::Set {
        output,
        value,
        span,
    })
}

fn build_initial_item(pair: P<'_>, base: usize) -> Res<Initial> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let target = build_ident(next(&mut it), base);
    let resets = match it.next() {
        Some(p) => build_assignments(p, base)?,
        None => Vec::new(),
    };
    Ok(Initial {
        target,
        resets,
        span,
    })
}

fn build_edge_item(pair: P<'_>, base: usize) -> Res<Edge> {
    let whole = span_of(&pair, base);
    let mut it = parts(pair).peekable();
    let mut allows = Vec::new();
    while let Some(p) = it.next_if(|p| p.as_rule() == Rule::allow) {
        allows.push(build_allow(p, base));
    }
    let source = build_edge_source(next(&mut it), base);
    let span = Span {
        start: source.span().start,
        end: whole.end,
    };
    let target = build_ident(next(&mut it), base);
    let guard = build_expr(next(&mut it), base)?.expr;
    let resets = match it.next() {
        Some(p) => build_assignments(p, base)?,
        None => Vec::new(),
    };
    Ok(Edge {
        allows,
        source,
        target,
        guard,
        resets,
        span,
    })
}

fn build_allow(pair: P<'_>, base: usize) -> Allow {
    let code = next(&mut parts(pair));
    Allow {
        code: code.as_str().to_string(),
        span: span_of(&code, base),
    }
}

fn build_edge_source(pair: P<'_>, base: usize) -> EdgeSource {
    let inner = next(&mut pair.into_inner());
    match inner.as_rule() {
        Rule::kw_any => EdgeSource::Any(span_of(&inner, base)),
        _ => EdgeSource::Named(build_ident(inner, base)),
    }
}

fn build_assignments(pair: P<'_>, base: usize) -> Res<Vec<Assign>> {
    parts(pair).map(|p| build_assignment(p, base)).collect()
}

fn build_assignment(pair: P<'_>, base: usize) -> Res<Assign> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let var = build_ident(next(&mut it), base);
    let value = build_expr(next(&mut it), base)?.expr;
    Ok(Assign { var, value, span })
}

// ---- expressions --------------------------------------------------------------------------------

fn binary(op: BinaryOp, lhs: Built, rhs: Built) -> Res<Built> {
    let span = lhs.expr.span.to(rhs.expr.span);
    let depth = lhs.depth.max(rhs.depth) + 1;
    node(
        ExprKind::Binary {
            op,
            lhs: Box::new(lhs.expr),
            rhs: Box::new(rhs.expr),
        },
        span,
        depth,
    )
}

fn unary(op: UnaryOp, op_span: Span, operand: Built) -> Res<Built> {
    let span = op_span.to(operand.expr.span);
    node(
        ExprKind::Unary {
            op,
            operand: Box::new(operand.expr),
        },
        span,
        operand.depth + 1,
    )
}

/// A left-associative chain `a op b op c ...` whose operands are built by `operand`.
fn left_chain(
    pair: P<'_>,
    base: usize,
    operand: fn(P<'_>, usize) -> Res<Built>,
    op_of: fn(&str) -> BinaryOp,
) -> Res<Built> {
    let mut it = pair.into_inner();
    let mut acc = operand(next(&mut it), base)?;
    while let Some(op) = it.next() {
        let op = op_of(op.as_str());
        let rhs = operand(next(&mut it), base)?;
        acc = binary(op, acc, rhs)?;
    }
    Ok(acc)
}

fn build_expr(pair: P<'_>, base: usize) -> Res<Built> {
    left_chain(pair, base, build_and_expr, |_| BinaryOp::Or)
}

fn build_and_expr(pair: P<'_>, base: usize) -> Res<Built> {
    left_chain(pair, base, build_not_expr, |_| BinaryOp::And)
}

fn build_not_expr(pair: P<'_>, base: usize) -> Res<Built> {
    let mut nots = Vec::new();
    let mut operand = None;
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::kw_not => nots.push(span_of(&p, base)),
            _ => operand = Some(build_cmp_expr(p, base)?),
        }
    }
    let mut acc = operand.expect("a `not` chain ends in an operand");
    for s in nots.into_iter().rev() {
        acc = unary(UnaryOp::Not, s, acc)?;
    }
    Ok(acc)
}

fn build_cmp_op(pair: &P<'_>) -> BinaryOp {
    match pair.as_str() {
        "<" => BinaryOp::Lt,
        "<=" => BinaryOp::Le,
        ">" => BinaryOp::Gt,
        ">=" => BinaryOp::Ge,
        "==" => BinaryOp::Eq,
        _ => BinaryOp::Ne,
    }
}

fn build_cmp_expr(pair: P<'_>, base: usize) -> Res<Built> {
    let mut it = pair.into_inner().peekable();
    let lhs = build_sum(next(&mut it), base)?;
    let Some(op_pair) = it.next() else {
        return Ok(lhs);
    };
    let op = build_cmp_op(&op_pair);
    let op_span = span_of(&op_pair, base);
    let rhs = build_sum(next(&mut it), base)?;
    let mut within = None;
    if it.peek().map(|p| p.as_rule()) == Some(Rule::kw_within) {
        let kw = span_of(&next(&mut it), base);
        let tol = build_sum(next(&mut it), base)?;
        if op != BinaryOp::Eq {
            return Err(Box::new(
                Diagnostic::error(
                    Code::Syntax,
                    kw,
                    format!("`within` goes only with `==`, not with `{}`", op.symbol()),
                )
                .with_secondary(op_span, "this comparison")
                .with_help("the fat comparison is `A == B within D`, which holds when |A − B| < D"),
            ));
        }
        within = Some(tol);
    }
    if let Some(extra) = it.find(|p| p.as_rule() == Rule::cmp_op) {
        return Err(Diagnostic::error(
            Code::Syntax,
            span_of(&extra, base),
            "comparisons do not chain",
        )
        .with_secondary(op_span, "after this comparison")
        .with_help("write `a < b and b < c`")
        .into());
    }
    match within {
        None => binary(op, lhs, rhs),
        Some(tol) => {
            let span = lhs.expr.span.to(tol.expr.span);
            let depth = lhs.depth.max(rhs.depth).max(tol.depth) + 1;
            node(
                ExprKind::Within {
                    lhs: Box::new(lhs.expr),
                    rhs: Box::new(rhs.expr),
                    tol: Box::new(tol.expr),
                },
                span,
                depth,
            )
        }
    }
}

fn build_sum(pair: P<'_>, base: usize) -> Res<Built> {
    left_chain(pair, base, build_product, |s| {
        if s == "+" {
            BinaryOp::Add
        } else {
            BinaryOp::Sub
        }
    })
}

fn build_product(pair: P<'_>, base: usize) -> Res<Built> {
    left_chain(pair, base, build_unary, |s| {
        if s == "*" {
            BinaryOp::Mul
        } else {
            BinaryOp::Div
        }
    })
}

fn build_unary(pair: P<'_>, base: usize) -> Res<Built> {
    let mut negs = Vec::new();
    let mut operand = None;
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::neg => negs.push(span_of(&p, base)),
            _ => operand = Some(build_power(p, base)?),
        }
    }
    let mut acc = operand.expect("a `-` chain ends in an operand");
    for s in negs.into_iter().rev() {
        acc = unary(UnaryOp::Neg, s, acc)?;
    }
    Ok(acc)
}

/// `a ^ -b ^ c` is `a ^ (-(b ^ c))`: right-associative, each exponent may carry its own `-`s.
fn build_power(pair: P<'_>, base: usize) -> Res<Built> {
    // Operands in order, each with the `-`s written before it.
    let mut operands: Vec<(Vec<Span>, Built)> = Vec::new();
    let mut negs = Vec::new();
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::neg => negs.push(span_of(&p, base)),
            Rule::pow_op => {}
            _ => operands.push((std::mem::take(&mut negs), build_postfix(p, base)?)),
        }
    }
    let (negs, mut acc) = operands.pop().expect("a power has an operand");
    for s in negs.into_iter().rev() {
        acc = unary(UnaryOp::Neg, s, acc)?;
    }
    while let Some((negs, lhs)) = operands.pop() {
        acc = binary(BinaryOp::Pow, lhs, acc)?;
        for s in negs.into_iter().rev() {
            acc = unary(UnaryOp::Neg, s, acc)?;
        }
    }
    Ok(acc)
}

fn build_postfix(pair: P<'_>, base: usize) -> Res<Built> {
    let mut it = pair.into_inner();
    let mut acc = build_atom(next(&mut it), base)?;
    for f in it {
        acc = build_field(f, base, acc)?;
    }
    Ok(acc)
}

fn build_field(pair: P<'_>, base: usize, operand: Built) -> Res<Built> {
    let span = operand.expr.span.to(span_of(&pair, base));
    let axis = if pair.as_str().ends_with('x') {
        Axis::X
    } else {
        Axis::Y
    };
    node(
        ExprKind::Field {
            base: Box::new(operand.expr),
            axis,
        },
        span,
        operand.depth + 1,
    )
}

fn build_atom(pair: P<'_>, base: usize) -> Res<Built> {
    let span = span_of(&pair, base);
    match pair.as_rule() {
        Rule::number => build_number(pair, base),
        Rule::kw_true => node(ExprKind::Bool(true), span, 1),
        Rule::kw_false => node(ExprKind::Bool(false), span, 1),
        Rule::vec_lit => build_vec_lit(pair, base),
        Rule::if_expr => build_if(pair, base),
        Rule::call => build_call(pair, base),
        Rule::name => build_name(pair, base),
        Rule::paren => build_paren(pair, base),
        r => unreachable!("not an atom: {r:?}"),
    }
}

fn build_number(pair: P<'_>, base: usize) -> Res<Built> {
    let span = span_of(&pair, base);
    let text: String = pair.as_str().chars().filter(|c| *c != '_').collect();
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => node(ExprKind::Number(v), span, 1),
        _ => Err(Box::new(Diagnostic::error(
            Code::Syntax,
            span,
            format!("the number `{}` is too large", pair.as_str()),
        ))),
    }
}

fn build_vec_lit(pair: P<'_>, base: usize) -> Res<Built> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let a = build_expr(next(&mut it), base)?;
    let b = build_expr(next(&mut it), base)?;
    let depth = a.depth.max(b.depth) + 1;
    node(
        ExprKind::Vec2(Box::new(a.expr), Box::new(b.expr)),
        span,
        depth,
    )
}

/// `if c1 then a1 else if c2 then a2 … else b`: the chain folded from the right, each `if`
/// spanning from its keyword to the end of the whole expression.
fn build_if(pair: P<'_>, base: usize) -> Res<Built> {
    let span = span_of(&pair, base);
    // The `if` keywords' starts, and the expressions: condition, branch, …, the last branch.
    let mut starts = Vec::new();
    let mut exprs = Vec::new();
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::kw_if => starts.push(base + p.as_span().start()),
            Rule::kw_then | Rule::kw_else => {}
            _ => exprs.push(build_expr(p, base)?),
        }
    }
    let mut acc = exprs.pop().expect("an `if` ends with its `else` branch");
    while let (Some(then), Some(cond), Some(start)) = (exprs.pop(), exprs.pop(), starts.pop()) {
        let depth = cond.depth.max(then.depth).max(acc.depth) + 1;
        acc = node(
            ExprKind::If {
                cond: Box::new(cond.expr),
                then: Box::new(then.expr),
                els: Box::new(acc.expr),
            },
            Span::new(start, span.end as usize),
            depth,
        )?;
    }
    Ok(acc)
}

fn build_call(pair: P<'_>, base: usize) -> Res<Built> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let func = build_ident(next(&mut it), base);
    let mut args = Vec::new();
    let mut depth = 0;
    for p in it {
        let a = build_expr(p, base)?;
        depth = depth.max(a.depth);
        args.push(a.expr);
    }
    node(ExprKind::Call { func, args }, span, depth + 1)
}

fn build_name(pair: P<'_>, base: usize) -> Res<Built> {
    let span = span_of(&pair, base);
    let ident = build_ident(next(&mut pair.into_inner()), base);
    node(ExprKind::Name(ident), span, 1)
}

/// Parentheses only group: the tree keeps the inner expression, with the span of the brackets.
fn build_paren(pair: P<'_>, base: usize) -> Res<Built> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let mut inner = build_expr(next(&mut it), base)?;
    inner.expr.span = span;
    Ok(inner)
}
