//! Expressions checked and lowered into the graph as they are read:
//! numbers, names, points, operators and function calls, each with its
//! type (scalar or point) and the diagnostics of its misuse.

use super::names::{self, function, Function, RESERVED};
use super::{Checker, Value};
use crate::diagnostic::did_you_mean;
use crate::diagnostic::{Code, Diagnostic, Span};
use crate::expr::{BinaryFn, NodeId, Param};
use crate::syntax::ast::{BinaryOp, Expr, ExprKind, Ident};

impl<'a> Checker<'a> {
    pub(super) fn expr(&mut self, e: &'a Expr) -> Value {
        let value = match &e.kind {
            ExprKind::Number(x) => Value::Scalar(self.graph.constant(*x)),
            ExprKind::Name(name) => self.name(name, &e.span),
            ExprKind::Point(components) => {
                let [x, y, z] = &**components;
                let vals = [self.expr(x), self.expr(y), self.expr(z)];
                let mut xyz = [self.graph.constant(0.0); 3];
                let mut ok = true;
                for (i, (v, c)) in vals.iter().zip([x, y, z]).enumerate() {
                    match v {
                        Value::Scalar(n) => xyz[i] = *n,
                        Value::Error => ok = false,
                        Value::Point { .. } => {
                            ok = false;
                            self.error(
                                Diagnostic::new(
                                    Code::PointOperandType,
                                    "a coordinate of a point must be a scalar",
                                )
                                .with_primary(c.span.clone(), "this is a point"),
                            );
                        }
                    }
                }
                if ok {
                    Value::Point {
                        xyz,
                        weight: self.graph.constant(1.0),
                    }
                } else {
                    Value::Error
                }
            }
            ExprKind::Negate(a) => match self.expr(a) {
                Value::Scalar(n) => Value::Scalar(self.graph.neg(n)),
                Value::Point { xyz, weight } => Value::Point {
                    xyz: xyz.map(|c| self.graph.neg(c)),
                    weight: self.graph.neg(weight),
                },
                Value::Error => Value::Error,
            },
            ExprKind::Complement(a) => match self.expr(a) {
                Value::Scalar(n) => Value::Scalar(self.graph.complement(n)),
                Value::Point { .. } => self.error(
                    Diagnostic::new(Code::MixedScalarPoint, "`~` cannot be applied to a point")
                        .with_primary(a.span.clone(), "this is a point")
                        .with_help("`~x` means 1 - x, and 1 minus a point is not defined"),
                ),
                Value::Error => Value::Error,
            },
            ExprKind::Binary(op, a, b) => {
                let (va, vb) = (self.expr(a), self.expr(b));
                self.binary(*op, va, vb, a, b)
            }
            ExprKind::Call(name, args) => self.call(name, args, &e.span),
        };
        self.check_finite(value, e)
    }

    /// A constant that folded to NaN or infinity is an error at its span.
    pub(super) fn check_finite(&mut self, value: Value, e: &Expr) -> Value {
        let nodes: &[NodeId] = match &value {
            Value::Scalar(n) => std::slice::from_ref(n),
            Value::Point { xyz, .. } => xyz,
            Value::Error => return value,
        };
        let constants = || nodes.iter().filter_map(|&n| self.graph.as_const(n));
        if let Some(c) = constants().find(|c| !c.is_finite()) {
            return self.error(
                Diagnostic::new(Code::NonFiniteConstant, format!("this constant is {c}"))
                    .with_primary(e.span.clone(), "not a finite number")
                    .with_help("a constant must be finite; check the domain of the functions used"),
            );
        }
        if let Some(c) = constants().find(|c| c.abs() > f32::MAX as f64) {
            return self.error(
                Diagnostic::new(
                    Code::F32Overflow,
                    format!("the constant {c:e} does not fit in a shader's 32-bit float"),
                )
                .with_primary(e.span.clone(), format!("larger than {:e}", f32::MAX))
                .with_help("shaders compute in f32; scale the solid's units down"),
            );
        }
        value
    }

    pub(super) fn name(&mut self, name: &str, span: &Span) -> Value {
        if let Some(p) = Param::from_name(name) {
            return Value::Scalar(self.graph.param(p));
        }
        if name == "pi" {
            return Value::Scalar(self.graph.constant(std::f64::consts::PI));
        }
        if let Some(b) = self.bindings.get(name) {
            return b.value;
        }
        if self.parts.contains_key(name) {
            return self.error(
                Diagnostic::new(
                    Code::UnknownName,
                    format!("`{name}` is a part, not a value"),
                )
                .with_primary(span.clone(), "used as a value")
                .with_help(format!("call it with its arguments: `{name}(...)`")),
            );
        }
        if function(name).is_some() {
            return self.error(
                Diagnostic::new(
                    Code::UnknownName,
                    format!("`{name}` is a function, not a value"),
                )
                .with_primary(span.clone(), "used as a value")
                .with_help(format!("call it: `{name}(x)`")),
            );
        }
        if let Some(error) = self.defined_later(name, span) {
            return error;
        }
        let known = self
            .bindings
            .keys()
            .copied()
            .chain(RESERVED.iter().copied())
            .collect::<Vec<_>>();
        let mut d = Diagnostic::new(Code::UnknownName, format!("unknown name `{name}`"))
            .with_primary(span.clone(), "not defined");
        if let Some(s) = did_you_mean(name, known) {
            d = d.with_help(format!("did you mean `{s}`?"));
        }
        self.error(d)
    }

    pub(super) fn binary(
        &mut self,
        op: BinaryOp,
        va: Value,
        vb: Value,
        a: &Expr,
        b: &Expr,
    ) -> Value {
        use Value::{Error, Point, Scalar};
        let g = &mut self.graph;
        match (op, va, vb) {
            (_, Error, _) | (_, _, Error) => Error,
            (BinaryOp::Div, _, Scalar(d)) if g.as_const(d) == Some(0.0) => self.error(
                Diagnostic::new(Code::DivisionByZero, "division by zero")
                    .with_primary(b.span.clone(), "this is 0"),
            ),
            (_, Scalar(x), Scalar(y)) => Scalar(match op {
                BinaryOp::Add => g.add(x, y),
                BinaryOp::Sub => g.sub(x, y),
                BinaryOp::Mul => g.mul(x, y),
                BinaryOp::Div => g.div(x, y),
                BinaryOp::Pow => g.binary(BinaryFn::Pow, x, y),
            }),
            (
                BinaryOp::Add | BinaryOp::Sub,
                Point { xyz: p, weight: wp },
                Point { xyz: q, weight: wq },
            ) => {
                let f = if op == BinaryOp::Add {
                    BinaryFn::Add
                } else {
                    BinaryFn::Sub
                };
                Point {
                    xyz: [0, 1, 2].map(|i| g.binary(f, p[i], q[i])),
                    weight: g.binary(f, wp, wq),
                }
            }
            (BinaryOp::Mul, Point { xyz, weight }, Scalar(s))
            | (BinaryOp::Mul, Scalar(s), Point { xyz, weight }) => Point {
                xyz: xyz.map(|c| g.mul(c, s)),
                weight: g.mul(weight, s),
            },
            (BinaryOp::Div, Point { xyz, weight }, Scalar(s)) => Point {
                xyz: xyz.map(|c| g.div(c, s)),
                weight: g.div(weight, s),
            },
            (BinaryOp::Add | BinaryOp::Sub, _, _) => {
                let verb = if op == BinaryOp::Add {
                    "add"
                } else {
                    "subtract"
                };
                self.error(
                    Diagnostic::new(
                        Code::MixedScalarPoint,
                        format!("cannot {verb} a {} and a {}", va.kind(), vb.kind()),
                    )
                    .with_primary(a.span.clone(), format!("this is a {}", va.kind()))
                    .with_secondary(b.span.clone(), format!("this is a {}", vb.kind()))
                    .with_help("points add to points and scalars to scalars; scale a point by a scalar with `*`"),
                )
            }
            (BinaryOp::Mul, Point { .. }, Point { .. }) => self.error(
                Diagnostic::new(Code::PointOperandType, "cannot multiply two points")
                    .with_primary(b.span.clone(), "this is a point")
                    .with_secondary(a.span.clone(), "this is a point too")
                    .with_help("scale a point by a scalar: `A*u`"),
            ),
            (BinaryOp::Div, _, Point { .. }) => self.error(
                Diagnostic::new(Code::PointOperandType, "cannot divide by a point")
                    .with_primary(b.span.clone(), "this is a point")
                    .with_help("a point can be divided by a scalar only"),
            ),
            _ => {
                let offender = if matches!(va, Point { .. }) { a } else { b };
                self.error(
                    Diagnostic::new(Code::PointOperandType, "`^` takes scalars, not points")
                        .with_primary(offender.span.clone(), "this is a point")
                        .with_help("raise a scalar to a power, then scale the point by it"),
                )
            }
        }
    }

    /// E0004 where `name`, used at `span`, is defined further down.
    pub(super) fn defined_later(&mut self, name: &str, span: &Span) -> Option<Value> {
        let def = self.definitions.get(name)?.clone();
        Some(
            self.error(
                Diagnostic::new(
                    Code::UseBeforeDefinition,
                    format!("`{name}` is used before it is defined"),
                )
                .with_primary(span.clone(), "used here")
                .with_secondary(def, "defined later here")
                .with_help("move the definition above its first use"),
            ),
        )
    }

    pub(super) fn call(&mut self, name: &Ident, args: &'a [Expr], span: &Span) -> Value {
        if let Some(part) = self.callable_part(&name.name) {
            return self.call_part(&part, args, span).0;
        }
        if let Some(part) = self.parts.get(name.name.as_str()) {
            let defined = part.name.span.clone();
            return self.error(
                Diagnostic::new(
                    Code::UnknownFunction,
                    format!("`{}` is not defined above this part", name.name),
                )
                .with_primary(name.span.clone(), "called here")
                .with_secondary(defined, "defined here")
                .with_help("a part calls only the parts defined above it: none calls itself"),
            );
        }
        if self.bindings.contains_key(name.name.as_str()) {
            return self.error(
                Diagnostic::new(
                    Code::UnknownFunction,
                    format!("`{}` is a value, not a function or part", name.name),
                )
                .with_primary(name.span.clone(), "called here")
                .with_help("multiply with `*`: `k*(u)`"),
            );
        }
        let values: Vec<Value> = args.iter().map(|a| self.expr(a)).collect();
        let Some(f) = function(&name.name) else {
            if let Some(error) = self.defined_later(&name.name, &name.span) {
                return error;
            }
            let mut d = Diagnostic::new(
                Code::UnknownFunction,
                format!("unknown function `{}`", name.name),
            )
            .with_primary(name.span.clone(), "no such function");
            let known = names::FUNCTIONS.iter().map(|f| f.0);
            if let Some(s) = did_you_mean(&name.name, known.chain(self.parts.keys().copied())) {
                d = d.with_help(format!("did you mean `{s}`?"));
            }
            return self.error(d);
        };
        let arity = f.arity();
        if args.len() != arity {
            let plural = if arity == 1 { "" } else { "s" };
            return self.error(
                Diagnostic::new(
                    Code::Arity,
                    format!(
                        "`{}` takes {arity} argument{plural}, but {} {} given",
                        name.name,
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                )
                .with_primary(span.clone(), format!("expected {arity} argument{plural}")),
            );
        }
        let mut scalars = Vec::with_capacity(arity);
        for (v, a) in values.iter().zip(args) {
            match v {
                Value::Scalar(n) => scalars.push(*n),
                Value::Error => return Value::Error,
                Value::Point { .. } => {
                    return self.error(
                        Diagnostic::new(
                            Code::PointFunctionArgument,
                            format!("`{}` takes scalars, not points", name.name),
                        )
                        .with_primary(a.span.clone(), "this is a point")
                        .with_help("apply the function to a coordinate or a parameter instead"),
                    )
                }
            }
        }
        let g = &mut self.graph;
        Value::Scalar(match f {
            Function::Unary(u) => g.unary(u, scalars[0]),
            Function::Binary(b) => g.binary(b, scalars[0], scalars[1]),
        })
    }
}
