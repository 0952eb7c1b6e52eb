//! The syntax tree of a solid file, with a source span on every node.

use crate::diagnostic::Span;

#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub statements: Vec<Statement>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Statement {
    /// `NAME = expr`
    Binding { name: Ident, value: Expr },
    /// `param NAME in [lo, hi]`
    Param {
        name: Ident,
        lo: Expr,
        hi: Expr,
        span: Span,
    },
    /// `solid NAME[i] [color (r, g, b)] { statements }` or
    /// `solid NAME[i] = PART(args) [color (r, g, b)]`: a solid of a scene
    /// (`[i]`, a repeat's counter, optional).
    Solid {
        name: Ident,
        index: Option<Ident>,
        color: Option<Expr>,
        body: SolidBody,
        span: Span,
    },
    /// `part NAME(params) { statements }`.
    Part {
        name: Ident,
        params: Vec<Ident>,
        body: Vec<Statement>,
        span: Span,
    },
    /// `for VAR in [lo, hi] { solids }`.
    Repeat {
        name: Ident,
        lo: Expr,
        hi: Expr,
        body: Vec<Statement>,
        span: Span,
    },
}

/// What a `solid` is made of.
#[derive(Clone, Debug, PartialEq)]
pub enum SolidBody {
    /// Its own statements.
    Block(Vec<Statement>),
    /// A call of a part.
    Call(Expr),
}

impl Statement {
    /// Whether it makes solids of a scene: a `solid`, or a `for` of them.
    pub fn is_solid(&self) -> bool {
        matches!(self, Statement::Solid { .. } | Statement::Repeat { .. })
    }

    /// The name the statement defines (or ranges, for `param`).
    pub fn name(&self) -> &Ident {
        match self {
            Statement::Binding { name, .. }
            | Statement::Param { name, .. }
            | Statement::Solid { name, .. }
            | Statement::Part { name, .. }
            | Statement::Repeat { name, .. } => name,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    Number(f64),
    Name(String),
    Point(Box<[Expr; 3]>),
    Negate(Box<Expr>),
    /// `~x`, the paper's x̄ = 1 - x.
    Complement(Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    Call(Ident, Vec<Expr>),
}
