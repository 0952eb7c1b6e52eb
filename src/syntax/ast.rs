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
    /// `import "PATH"`: `name` holds the path as written, its span the
    /// quoted text.
    Import { name: Ident },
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
            | Statement::Import { name }
            | Statement::Repeat { name, .. } => name,
        }
    }

    /// Moves every span by `by` (a file's spans into the span space of
    /// the file that imports it).
    pub fn shift(&mut self, by: usize) {
        let span = |s: &mut Span| *s = s.start + by..s.end + by;
        match self {
            Statement::Binding { name, value } => {
                span(&mut name.span);
                value.shift(by);
            }
            Statement::Param {
                name,
                lo,
                hi,
                span: s,
            }
            | Statement::Repeat {
                name,
                lo,
                hi,
                span: s,
                ..
            } => {
                span(&mut name.span);
                span(s);
                lo.shift(by);
                hi.shift(by);
            }
            Statement::Import { name } => span(&mut name.span),
            Statement::Solid { .. } | Statement::Part { .. } => {}
        }
        match self {
            Statement::Solid {
                name,
                index,
                color,
                body,
                span: s,
            } => {
                for ident in std::iter::once(name).chain(index.as_mut()) {
                    span(&mut ident.span);
                }
                span(s);
                if let Some(c) = color {
                    c.shift(by);
                }
                match body {
                    SolidBody::Block(statements) => statements.iter_mut().for_each(|s| s.shift(by)),
                    SolidBody::Call(call) => call.shift(by),
                }
            }
            Statement::Part {
                name,
                params,
                body,
                span: s,
            } => {
                for ident in std::iter::once(name).chain(params.iter_mut()) {
                    span(&mut ident.span);
                }
                span(s);
                body.iter_mut().for_each(|s| s.shift(by));
            }
            Statement::Repeat { body, .. } => body.iter_mut().for_each(|s| s.shift(by)),
            _ => {}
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

impl Expr {
    /// Moves every span by `by` ([`Statement::shift`]).
    fn shift(&mut self, by: usize) {
        self.span = self.span.start + by..self.span.end + by;
        match &mut self.kind {
            ExprKind::Number(_) | ExprKind::Name(_) => {}
            ExprKind::Point(xyz) => xyz.iter_mut().for_each(|e| e.shift(by)),
            ExprKind::Negate(e) | ExprKind::Complement(e) => e.shift(by),
            ExprKind::Binary(_, a, b) => {
                a.shift(by);
                b.shift(by);
            }
            ExprKind::Call(name, args) => {
                name.span = name.span.start + by..name.span.end + by;
                args.iter_mut().for_each(|e| e.shift(by));
            }
        }
    }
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
