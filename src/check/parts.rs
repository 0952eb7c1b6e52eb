//! Calls of parts (`PART(args)`): which part a call may reach, its
//! arguments bound to its parameters, its body checked as a solid of its
//! own; and a solid's colour.

use super::{
    same_mistake, Binding, Checker, Part, PartValue, Value, MAX_CALL_DEPTH, MAX_PART_CALLS,
};
use crate::diagnostic::did_you_mean;
use crate::diagnostic::{Code, Diagnostic, Span};
use crate::syntax::ast::{Expr, Ident};
use crate::syntax::SOLID_NAME;
use std::rc::Rc;

impl<'a> Checker<'a> {
    /// The part `name` as a call here may reach it.
    pub(super) fn callable_part(&self, name: &str) -> Option<Rc<Part<'a>>> {
        self.parts
            .get(name)
            .filter(|p| p.order < self.callable)
            .cloned()
    }

    /// A solid's part call: the part's value and ranges, or None (said).
    pub(super) fn solid_call(
        &mut self,
        name: &'a Ident,
        args: &'a [Expr],
        span: &Span,
    ) -> Option<PartValue> {
        let Some(part) = self.callable_part(&name.name) else {
            let mut d = Diagnostic::new(
                Code::UnknownFunction,
                format!("unknown part `{}`", name.name),
            )
            .with_primary(name.span.clone(), "no such part");
            if let Some(s) = did_you_mean(&name.name, self.parts.keys().copied()) {
                d = d.with_help(format!("did you mean `{s}`?"));
            }
            self.error(d);
            return None;
        };
        Some(self.call_part(&part, args, span))
    }

    /// Evaluates a call of `part`: its statements with its parameters bound
    /// to the arguments. What goes wrong inside is labelled with the call.
    pub(super) fn call_part(
        &mut self,
        part: &Part<'a>,
        args: &'a [Expr],
        span: &Span,
    ) -> PartValue {
        let none = [None, None, None];
        let values: Vec<Value> = args.iter().map(|a| self.expr(a)).collect();
        let name = &part.name.name;
        let wanted = part.params.len();
        if args.len() != wanted {
            let plural = if wanted == 1 { "" } else { "s" };
            let d = Diagnostic::new(
                Code::Arity,
                format!(
                    "the part `{name}` takes {wanted} argument{plural}, but {} {} given",
                    args.len(),
                    if args.len() == 1 { "was" } else { "were" }
                ),
            )
            .with_primary(span.clone(), format!("expected {wanted} argument{plural}"))
            .with_secondary(part.name.span.clone(), "the part is defined here");
            return (self.error(d), none);
        }
        if values.iter().any(|v| matches!(v, Value::Error)) {
            return (Value::Error, none);
        }
        let calls = self.calls.get() + 1;
        self.calls.set(calls);
        if calls > MAX_PART_CALLS {
            if calls == MAX_PART_CALLS + 1 {
                self.error(
                    Diagnostic::new(
                        Code::TooLarge,
                        format!("the file calls parts more than {MAX_PART_CALLS} times"),
                    )
                    .with_primary(span.clone(), "the limit is reached here")
                    .with_help("a part that calls another twice doubles the work at every level"),
                );
            }
            return (Value::Error, none);
        }
        if self.depth >= MAX_CALL_DEPTH {
            let d = Diagnostic::new(
                Code::TooDeep,
                format!("parts call parts deeper than {MAX_CALL_DEPTH} levels"),
            )
            .with_primary(span.clone(), "too deep here");
            return (self.error(d), none);
        }
        let mut scope = part.scope.clone();
        for (param, value) in part.params.iter().zip(values) {
            scope.insert(
                &param.name,
                Binding {
                    value,
                    span: param.span.clone(),
                },
            );
        }
        let outer = (
            std::mem::replace(&mut self.bindings, scope),
            std::mem::take(&mut self.definitions),
            std::mem::take(&mut self.ranges),
            std::mem::replace(&mut self.callable, part.order),
        );
        self.depth += 1;
        let before = self.diagnostics.0.len();
        self.define(part.body);
        for statement in part.body {
            self.statement(statement);
        }
        let value = match self.bindings.get(SOLID_NAME) {
            Some(b) => b.value,
            None => self.error(
                Diagnostic::new(
                    Code::MissingSolid,
                    format!("the part `{name}` defines no `M`"),
                )
                .with_primary(
                    part.name.span.clone(),
                    "expected a line `M = ...` in this part",
                )
                .with_help("a part's value is its `M`, a point or a scalar"),
            ),
        };
        let ranges = std::mem::replace(&mut self.ranges, outer.2);
        self.bindings = outer.0;
        self.definitions = outer.1;
        self.callable = outer.3;
        self.depth -= 1;
        // Each mistake once, with the call it was found through.
        let mut found: Vec<Diagnostic> = self.diagnostics.0.drain(before..).collect();
        found.retain(|d| !self.diagnostics.iter().any(|e| same_mistake(e, d)));
        for d in found {
            let d = d.with_secondary(span.clone(), format!("in this call of `{name}`"));
            self.diagnostics.push(d);
        }
        (value, ranges)
    }

    /// A solid's colour: a constant point in [0, 1]³.
    pub(super) fn color(&mut self, e: &'a Expr) -> Option<[f64; 3]> {
        let value = self.expr(e);
        let rgb = match value {
            Value::Point { xyz, .. } => xyz.map(|c| self.graph.as_const(c)),
            Value::Scalar(_) => [None; 3],
            Value::Error => return None,
        };
        if let [Some(r), Some(g), Some(b)] = rgb {
            if [r, g, b].iter().all(|c| (0.0..=1.0).contains(c)) {
                return Some([r, g, b]);
            }
        }
        let label = match value {
            Value::Scalar(_) => "a scalar, not (r, g, b)",
            _ => "not three constants in [0, 1]",
        };
        // Bytes, as a paint program gives them: the shares are them / 255.
        let help = match rgb {
            [Some(r), Some(g), Some(b)]
                if [r, g, b]
                    .iter()
                    .all(|c| (0.0..=255.0).contains(c) && c.fract() == 0.0) =>
            {
                let share = |c: f64| format!("{:.3}", c / 255.0);
                format!(
                    "for 0–255 values, divide by 255: `color ({}, {}, {})`",
                    share(r),
                    share(g),
                    share(b)
                )
            }
            _ => "write the red, green and blue shares, e.g. `color (0.8, 0.3, 0.2)`".to_string(),
        };
        self.error(
            Diagnostic::new(Code::BadColor, "a colour must be three constants in [0, 1]")
                .with_primary(e.span.clone(), label)
                .with_help(help),
        );
        None
    }
}
