//! The untyped syntax tree of a `.ha` file, as the parser builds it.
//!
//! Every node keeps the byte span it came from; lines and columns are computed only when a
//! diagnostic is rendered. Nothing here knows about pest.

pub use hexa_diag::{Span, Type};

/// A name as written, with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A whole file: `automaton NAME` and the items in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    pub name: Ident,
    pub items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Param(Param),
    Require(Require),
    Input(Input),
    Output(Output),
    Var(Var),
    Let(Let),
    Guard(GuardDef),
    Behaviour(Behaviour),
    Initial(Initial),
    Edge(Edge),
}

impl Item {
    /// The span of the whole item.
    pub fn span(&self) -> Span {
        match self {
            Item::Param(x) => x.span,
            Item::Require(x) => x.span,
            Item::Input(x) => x.span,
            Item::Output(x) => x.span,
            Item::Var(x) => x.span,
            Item::Let(x) => x.span,
            Item::Guard(x) => x.span,
            Item::Behaviour(x) => x.span,
            Item::Initial(x) => x.span,
            Item::Edge(x) => x.span,
        }
    }
}

/// A type as written, with its span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TypeAnn {
    pub ty: Type,
    pub span: Span,
}

/// `param NAME [: TYPE] = EXPR`
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: Ident,
    pub ty: Option<TypeAnn>,
    pub value: Expr,
    pub span: Span,
}

/// `require EXPR, "message"`
#[derive(Debug, Clone, PartialEq)]
pub struct Require {
    pub cond: Expr,
    /// The message with its escapes resolved.
    pub message: String,
    pub span: Span,
}

/// A port as written: `robot.reference`.
#[derive(Debug, Clone, PartialEq)]
pub struct PortRef {
    pub path: String,
    pub span: Span,
}

/// A declared range: `[lo, hi]` (a real, or each component of a vec2) or `[xlo, xhi] [ylo, yhi]`.
#[derive(Debug, Clone, PartialEq)]
pub enum RangeSpec {
    Scalar {
        lo: Expr,
        hi: Expr,
        span: Span,
    },
    Vec2 {
        x: (Expr, Expr),
        y: (Expr, Expr),
        span: Span,
    },
}

impl RangeSpec {
    pub fn span(&self) -> Span {
        match self {
            RangeSpec::Scalar { span, .. } | RangeSpec::Vec2 { span, .. } => *span,
        }
    }
}

/// `input NAME: TYPE from PORT [in RANGE]`
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    pub name: Ident,
    pub ty: TypeAnn,
    pub port: PortRef,
    pub range: Option<RangeSpec>,
    pub span: Span,
}

/// `output NAME: TYPE to PORT [= EXPR]`
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    pub name: Ident,
    pub ty: TypeAnn,
    pub port: PortRef,
    pub default: Option<Expr>,
    pub span: Span,
}

/// `var NAME: TYPE = EXPR [in RANGE]`
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    pub name: Ident,
    pub ty: TypeAnn,
    pub init: Expr,
    pub range: Option<RangeSpec>,
    pub span: Span,
}

/// `let NAME = EXPR`
#[derive(Debug, Clone, PartialEq)]
pub struct Let {
    pub name: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `guard NAME = EXPR`
#[derive(Debug, Clone, PartialEq)]
pub struct GuardDef {
    pub name: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `behaviour NAME { LINE* }`
#[derive(Debug, Clone, PartialEq)]
pub struct Behaviour {
    pub name: Ident,
    pub lines: Vec<BehaviourLine>,
    pub span: Span,
}

/// One line inside a behaviour's braces.
#[derive(Debug, Clone, PartialEq)]
pub enum BehaviourLine {
    /// `der VAR = EXPR`
    Der { var: Ident, value: Expr, span: Span },
    /// `OUTPUT = EXPR`
    Set {
        output: Ident,
        value: Expr,
        span: Span,
    },
    /// `invariant EXPR`
    Invariant { cond: Expr, span: Span },
}

/// `initial NAME [do ASSIGNMENTS]`
#[derive(Debug, Clone, PartialEq)]
pub struct Initial {
    pub target: Ident,
    pub resets: Vec<Assign>,
    pub span: Span,
}

/// The source of an edge: a behaviour, or `any`.
#[derive(Debug, Clone, PartialEq)]
pub enum EdgeSource {
    Any(Span),
    Named(Ident),
}

impl EdgeSource {
    pub fn span(&self) -> Span {
        match self {
            EdgeSource::Any(s) => *s,
            EdgeSource::Named(i) => i.span,
        }
    }
}

/// `[allow CODE]... SOURCE -> TARGET when EXPR [do ASSIGNMENTS]`
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// The findings the author states are intended (`allow overlapping-edges`), as written.
    pub allows: Vec<Allow>,
    pub source: EdgeSource,
    pub target: Ident,
    pub guard: Expr,
    pub resets: Vec<Assign>,
    /// From the source to the end (the `allow`s before it left out).
    pub span: Span,
}

/// `allow CODE` before an edge: the code as written (`sema` resolves it), and where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Allow {
    pub code: String,
    pub span: Span,
}

/// `VAR := EXPR`
#[derive(Debug, Clone, PartialEq)]
pub struct Assign {
    pub var: Ident,
    pub value: Expr,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

impl Expr {
    /// Calls `f` on every name written in the expression, left to right (function names and
    /// fields are not names). The recursion is bounded by the parser's `MAX_EXPR_DEPTH`.
    pub fn each_name<'a>(&'a self, f: &mut impl FnMut(&'a Ident)) {
        match &self.kind {
            ExprKind::Name(i) => f(i),
            ExprKind::Number(_) | ExprKind::Bool(_) => {}
            ExprKind::Vec2(a, b) | ExprKind::Binary { lhs: a, rhs: b, .. } => {
                a.each_name(f);
                b.each_name(f);
            }
            ExprKind::Call { args, .. } => args.iter().for_each(|a| a.each_name(f)),
            ExprKind::Field { base: a, .. } | ExprKind::Unary { operand: a, .. } => a.each_name(f),
            ExprKind::Within {
                lhs: a,
                rhs: b,
                tol: c,
            }
            | ExprKind::If {
                cond: a,
                then: b,
                els: c,
            } => {
                a.each_name(f);
                b.each_name(f);
                c.each_name(f);
            }
        }
    }
}

/// `.x` or `.y`
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    X,
    Y,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    Neg,
    Not,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    Or,
    And,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl BinaryOp {
    /// The operator as written in a `.ha` file.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Or => "or",
            BinaryOp::And => "and",
            BinaryOp::Lt => "<",
            BinaryOp::Le => "<=",
            BinaryOp::Gt => ">",
            BinaryOp::Ge => ">=",
            BinaryOp::Eq => "==",
            BinaryOp::Ne => "!=",
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
            BinaryOp::Pow => "^",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A number literal (all numbers are reals).
    Number(f64),
    /// `true` or `false`.
    Bool(bool),
    /// `[a, b]`
    Vec2(Box<Expr>, Box<Expr>),
    /// A name: a declaration, or a built-in (`pi`, `t`, `dwell`), resolved by `sema`.
    Name(Ident),
    /// `f(args)`: a function, or `entry(EXPR)`, resolved by `sema`.
    Call {
        func: Ident,
        args: Vec<Expr>,
    },
    /// `base.x` / `base.y`
    Field {
        base: Box<Expr>,
        axis: Axis,
    },
    Unary {
        op: UnaryOp,
        operand: Box<Expr>,
    },
    Binary {
        op: BinaryOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `lhs == rhs within tol`: the fat comparison |lhs − rhs| < tol.
    Within {
        lhs: Box<Expr>,
        rhs: Box<Expr>,
        tol: Box<Expr>,
    },
    /// `if cond then then else els`: only the branch the condition picks is evaluated.
    If {
        cond: Box<Expr>,
        then: Box<Expr>,
        els: Box<Expr>,
    },
}
