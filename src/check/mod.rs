//! Syntax tree → checked solid: names, types, parameter ranges, constants and
//! the affine condition, lowered into the expression graph as it goes.

mod expr;
mod names;
mod numeric;
mod parts;

use crate::diagnostic::{Code, Diagnostic, Diagnostics, Span};
use crate::expr::{Graph, NodeId, Param, Vec3};
use crate::solid::{Range, Solid};
use crate::syntax::ast::{Expr, ExprKind, File, Ident, SolidBody, Statement};
use names::{function, RESERVED};
use std::cell::Cell;
use std::collections::HashMap;
use std::rc::Rc;

pub use crate::limits::MAX_GRAPH_NODES;
use crate::syntax::SOLID_NAME;

/// Solids in one scene, repeats expanded.
pub const MAX_SOLIDS: usize = 1000;

/// Calls of parts while a file is checked: a part calling the one before
/// it twice, and so on, would take exponential time without it.
pub const MAX_PART_CALLS: usize = 100_000;

/// Part calls within part calls: as deep as brackets may nest.
pub const MAX_CALL_DEPTH: usize = crate::syntax::MAX_NESTING;

/// A checked value: a scalar, or a point with the weight it carries in the
/// affine sum (a point literal or named point weighs 1, A*p weighs p).
#[derive(Clone, Copy, Debug)]
enum Value {
    Scalar(NodeId),
    Point {
        xyz: Vec3,
        weight: NodeId,
    },
    /// Already reported; stops one mistake from causing a cascade.
    Error,
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "scalar",
            Value::Point { .. } => "point",
            Value::Error => "erroneous value",
        }
    }
}

#[derive(Clone)]
struct Binding {
    value: Value,
    span: Span,
}

#[derive(Clone)]
struct Checker<'a> {
    graph: Graph,
    diagnostics: Diagnostics,
    bindings: HashMap<&'a str, Binding>,
    /// The first definition of every name in the file, to tell "defined
    /// later" apart from "never defined".
    definitions: HashMap<&'a str, Span>,
    ranges: [Option<(Range, Span)>; 3],
    /// The parts defined so far.
    parts: HashMap<&'a str, Rc<Part<'a>>>,
    /// Inside a part's call, the parts it may call: those defined above it
    /// (by their order), so that none recurses.
    callable: usize,
    /// How many part calls the checker is inside.
    depth: usize,
    /// Part calls evaluated so far in the whole file, every solid's
    /// (`MAX_PART_CALLS`).
    calls: Rc<Cell<usize>>,
}

/// A part as defined: its parameters, its statements, and the names bound
/// above it (what its statements see besides its parameters).
struct Part<'a> {
    /// How many parts were defined before it.
    order: usize,
    name: &'a Ident,
    params: &'a [Ident],
    body: &'a [Statement],
    scope: HashMap<&'a str, Binding>,
}

/// What a part's call gave: the value of its `M`, and the ranges its
/// statements set (those of a solid made by the call).
type PartValue = (Value, [Option<(Range, Span)>; 3]);

/// One solid of a checked file: `M` in a file of one solid, or a `solid`
/// block of a scene.
#[derive(Clone, Debug)]
pub struct NamedSolid {
    /// The block's name, or `M`.
    pub name: String,
    /// Where the name stands in the source.
    pub span: Span,
    /// The block's colour (RGB in [0, 1]), where it gives one.
    pub color: Option<[f64; 3]>,
    /// The solid.
    pub solid: Solid,
}

/// Checks a parsed file: its one solid `M`, or the solids of its `solid`
/// statements (blocks and part calls, repeats expanded; each sees the
/// top-level names, ranges and parts, and its own). Returns the solids only
/// when there are no errors; the diagnostics hold every error and warning
/// found.
pub fn check(file: &File) -> (Option<Vec<NamedSolid>>, Diagnostics) {
    let mut top = Checker {
        graph: Graph::new(),
        diagnostics: Diagnostics::default(),
        bindings: HashMap::new(),
        definitions: HashMap::new(),
        ranges: [None, None, None],
        parts: HashMap::new(),
        callable: usize::MAX,
        depth: 0,
        calls: Rc::new(Cell::new(0)),
    };
    top.define(&file.statements);
    let mut solids = Vec::new();
    for statement in &file.statements {
        match statement {
            Statement::Solid { .. } | Statement::Repeat { .. } => solids.push(statement),
            _ => top.statement(statement),
        }
    }
    if solids.is_empty() {
        let solid = top.finish(file, None);
        let named = solid.map(|solid| {
            let span = top.bindings[SOLID_NAME].span.clone();
            vec![NamedSolid {
                name: SOLID_NAME.to_string(),
                span,
                color: None,
                solid,
            }]
        });
        return (named, top.diagnostics);
    }
    if let Some(m) = top.bindings.remove(SOLID_NAME) {
        top.error(
            Diagnostic::new(
                Code::SolidOutsideBlock,
                "`M` at the top level of a file of `solid` blocks",
            )
            .with_primary(m.span, "outside every solid block")
            .with_secondary(solids[0].name().span.clone(), "a solid block")
            .with_help(
                "move `M = ...` into a `solid NAME { ... }` block, or give each solid its own block",
            ),
        );
    }
    let mut scene = SceneCheck {
        file,
        shared: top.diagnostics.0.len(),
        diagnostics: top.diagnostics.clone(),
        top,
        solids: Vec::new(),
        seen: HashMap::new(),
    };
    for statement in solids {
        match statement {
            Statement::Repeat {
                name, lo, hi, body, ..
            } => {
                let Some(counts) = scene.top.repeat_range(lo, hi) else {
                    scene
                        .diagnostics
                        .0
                        .extend(scene.top.diagnostics.0.drain(scene.shared..));
                    continue;
                };
                for i in counts {
                    for solid in body {
                        scene.solid(solid, Some((name, i)));
                    }
                }
            }
            _ => scene.solid(statement, None),
        }
    }
    let ok = !scene.diagnostics.has_errors();
    (ok.then_some(scene.solids), scene.diagnostics)
}

/// The solids of a scene as they are checked, one a `solid` statement
/// (each a repeat's count of times).
struct SceneCheck<'a, 'f> {
    file: &'f File,
    /// The top level as checked: every solid starts from a copy.
    top: Checker<'a>,
    /// How many of the diagnostics are the top level's.
    shared: usize,
    diagnostics: Diagnostics,
    solids: Vec<NamedSolid>,
    seen: HashMap<String, Span>,
}

impl<'a> SceneCheck<'a, '_> {
    /// Checks one `solid` statement, in a repeat at `counter` (its name and
    /// this round's value).
    fn solid(&mut self, statement: &'a Statement, counter: Option<(&'a Ident, i64)>) {
        let Statement::Solid {
            name,
            index,
            color,
            body,
            ..
        } = statement
        else {
            return;
        };
        let mut block = self.top.clone();
        if let Some(index) = index
            .as_ref()
            .filter(|ix| counter.is_none_or(|(var, _)| ix.name != var.name))
        {
            block.error(
                Diagnostic::new(
                    Code::UnknownName,
                    format!("unknown counter `{}`", index.name),
                )
                .with_primary(index.span.clone(), "not the counter of a `for` around it")
                .with_help("a solid's `[i]` names the counter of the `for` it stands in"),
            );
        }
        let full_name = match (index, counter) {
            (Some(_), Some((_, i))) => format!("{}[{i}]", name.name),
            _ => name.name.clone(),
        };
        if self.solids.len() >= MAX_SOLIDS {
            // `keep` says it once.
            block.error(
                Diagnostic::new(
                    Code::TooLarge,
                    format!("the scene has more than {MAX_SOLIDS} solids"),
                )
                .with_primary(name.span.clone(), "the limit is reached here"),
            );
            self.keep(block);
            return;
        }
        if let Some(first) = self.seen.get(&full_name) {
            let first = first.clone();
            // The same statement again: a `for` repeats a name without its
            // counter.
            let help = match (counter, index) {
                (Some((var, _)), None) if first == name.span => format!(
                    "the `for` repeats this solid: name each round's by the counter, `solid {}[{}]`",
                    name.name, var.name
                ),
                _ => "each solid has its own name; rename one of them".to_string(),
            };
            let diagnostic = Diagnostic::new(
                Code::DuplicateDefinition,
                format!("the solid `{full_name}` is defined twice"),
            );
            let diagnostic = match first == name.span {
                true => {
                    diagnostic.with_primary(name.span.clone(), "defined again in the next round")
                }
                false => diagnostic
                    .with_primary(name.span.clone(), "defined again here")
                    .with_secondary(first, "first defined here"),
            };
            block.error(diagnostic.with_help(help));
            self.keep(block);
            return;
        }
        self.seen.insert(full_name.clone(), name.span.clone());
        if let Some((var, i)) = counter {
            let value = Value::Scalar(block.graph.constant(i as f64));
            block.bind(var, value);
        }
        match body {
            SolidBody::Block(statements) => {
                block.define(statements);
                for statement in statements {
                    block.statement(statement);
                }
            }
            SolidBody::Call(call) => {
                if let ExprKind::Call(part, args) = &call.kind {
                    // A part that is not there was said: the solid is
                    // then an error, not one without `M`.
                    let (value, ranges) = block
                        .solid_call(part, args, &call.span)
                        .unwrap_or((Value::Error, [None, None, None]));
                    // The part's ranges, else the top level's.
                    for (own, part) in block.ranges.iter_mut().zip(ranges) {
                        if part.is_some() {
                            *own = part;
                        }
                    }
                    let span = call.span.clone();
                    block.bindings.insert(SOLID_NAME, Binding { value, span });
                }
            }
        }
        let color = color.as_ref().and_then(|e| block.color(e));
        let solid = block.finish(self.file, Some(name));
        self.keep(block);
        if let Some(solid) = solid {
            self.solids.push(NamedSolid {
                name: full_name,
                span: name.span.clone(),
                color,
                solid,
            });
        }
    }

    /// Keeps what `block` found past the top level's diagnostics, once: a
    /// repeat's rounds find the same mistakes again.
    fn keep(&mut self, mut block: Checker<'a>) {
        for d in block.diagnostics.0.drain(self.shared..) {
            if !self.diagnostics.iter().any(|e| same_mistake(e, &d)) {
                self.diagnostics.push(d);
            }
        }
    }
}

/// Whether two diagnostics report one mistake: the same code and headline
/// at the same place (whatever call they were found through).
fn same_mistake(a: &Diagnostic, b: &Diagnostic) -> bool {
    let primary = |d: &Diagnostic| d.labels.iter().find(|l| l.primary).map(|l| l.span.clone());
    a.code == b.code && a.message == b.message && primary(a) == primary(b)
}

impl<'a> Checker<'a> {
    /// Notes where each binding of `statements` first stands.
    fn define(&mut self, statements: &'a [Statement]) {
        for statement in statements {
            if let Statement::Binding { name, .. } | Statement::Part { name, .. } = statement {
                self.definitions
                    .entry(name.name.as_str())
                    .or_insert(name.span.clone());
            }
        }
    }

    /// A repeat's counts: constant integers from `lo` to `hi`, at most
    /// `MAX_SOLIDS` of them.
    fn repeat_range(
        &mut self,
        lo: &'a Expr,
        hi: &'a Expr,
    ) -> Option<std::ops::RangeInclusive<i64>> {
        let (l, h) = (self.constant_bound(lo), self.constant_bound(hi));
        let (l, h) = (l?, h?);
        let integer = |x: f64| x.fract() == 0.0 && x.abs() <= MAX_SOLIDS as f64;
        if integer(l) && integer(h) && l <= h {
            return Some(l as i64..=h as i64);
        }
        self.error(
            Diagnostic::new(
                Code::RepeatRange,
                format!("a `for` counts over integers from lo to hi, not [{l}, {h}]"),
            )
            .with_primary(lo.span.start..hi.span.end, "not two integers lo <= hi")
            .with_help(format!(
                "write `for i in [1, 12]`: whole numbers within ±{MAX_SOLIDS}, the first not above the second"
            )),
        );
        None
    }

    /// Defines a part, seeing the names bound above it and calling the
    /// parts above it.
    fn part(&mut self, name: &'a Ident, params: &'a [Ident], body: &'a [Statement]) {
        if !self.definable(name) {
            return;
        }
        for (k, param) in params.iter().enumerate() {
            if let Some(first) = params[..k].iter().find(|p| p.name == param.name) {
                let d = Diagnostic::new(
                    Code::DuplicateDefinition,
                    format!("the parameter `{}` is named twice", param.name),
                )
                .with_primary(param.span.clone(), "named again here")
                .with_secondary(first.span.clone(), "first named here");
                self.error(d);
                return;
            }
            if RESERVED.contains(&param.name.as_str()) || function(&param.name).is_some() {
                self.reserved(param);
                return;
            }
        }
        let part = Part {
            order: self.parts.len(),
            name,
            params,
            body,
            scope: self.bindings.clone(),
        };
        self.parts.insert(&name.name, Rc::new(part));
    }

    /// Whether `name` may be defined here: not reserved, not a name or part
    /// defined already (said where not).
    fn definable(&mut self, name: &Ident) -> bool {
        if RESERVED.contains(&name.name.as_str()) || function(&name.name).is_some() {
            self.reserved(name);
            return false;
        }
        let first = match (
            self.bindings.get(name.name.as_str()),
            self.parts.get(name.name.as_str()),
        ) {
            (Some(b), _) => b.span.clone(),
            (None, Some(p)) => p.name.span.clone(),
            (None, None) => return true,
        };
        self.error(
            Diagnostic::new(
                Code::DuplicateDefinition,
                format!("`{}` is defined twice", name.name),
            )
            .with_primary(name.span.clone(), "defined again here")
            .with_secondary(first, "first defined here")
            .with_help("each name is defined once; rename one of them"),
        );
        false
    }

    /// E0005 at `name`.
    fn reserved(&mut self, name: &Ident) {
        self.error(
            Diagnostic::new(
                Code::ReservedName,
                format!("`{}` is reserved and cannot be defined", name.name),
            )
            .with_primary(name.span.clone(), "reserved name")
            .with_help("u, v, w are the parameters, pi is a constant; pick another name"),
        );
    }

    fn error(&mut self, d: Diagnostic) -> Value {
        self.diagnostics.push(d);
        Value::Error
    }

    fn statement(&mut self, statement: &'a Statement) {
        if self.graph.len() > MAX_GRAPH_NODES {
            return;
        }
        match statement {
            Statement::Binding { name, value } => {
                let v = self.expr(value);
                self.bind(name, v);
            }
            Statement::Param { name, lo, hi, span } => self.param(name, lo, hi, span),
            Statement::Part {
                name, params, body, ..
            } => self.part(name, params, body),
            // Solids are checked each on its own (`check`); the grammar
            // nests none. Imports were replaced by what they import
            // (`syntax::resolve_imports`), or said.
            Statement::Solid { .. } | Statement::Repeat { .. } | Statement::Import { .. } => {}
        }
        if self.graph.len() > MAX_GRAPH_NODES {
            let span = statement.name().span.clone();
            self.error(
                Diagnostic::new(
                    Code::GraphTooLarge,
                    format!("the solid's expression graph exceeds {MAX_GRAPH_NODES} nodes"),
                )
                .with_primary(span, "the limit is reached here")
                .with_help("simplify the solid; shared parts count once, so name repeated pieces"),
            );
        }
    }

    fn bind(&mut self, name: &'a Ident, value: Value) {
        if !self.definable(name) {
            return;
        }
        self.bindings.insert(
            &name.name,
            Binding {
                value,
                span: name.span.clone(),
            },
        );
    }

    fn param(&mut self, name: &Ident, lo: &'a Expr, hi: &'a Expr, span: &Span) {
        let Some(p) = Param::from_name(&name.name) else {
            self.error(
                Diagnostic::new(
                    Code::NotAParameter,
                    format!("`{}` is not a parameter", name.name),
                )
                .with_primary(name.span.clone(), "not u, v or w")
                .with_help("a solid has the three parameters u, v and w"),
            );
            return;
        };
        let (lo_value, hi_value) = (self.constant_bound(lo), self.constant_bound(hi));
        let (Some(l), Some(h)) = (lo_value, hi_value) else {
            return;
        };
        if l >= h || l.is_nan() || h.is_nan() {
            self.error(
                Diagnostic::new(
                    Code::EmptyRange,
                    format!("the range of `{}` is empty: [{l}, {h}]", name.name),
                )
                .with_primary(
                    lo.span.start..hi.span.end,
                    "lower bound is not below upper bound",
                )
                .with_help("write the range as [lo, hi] with lo < hi"),
            );
            return;
        }
        if let Some((_, first)) = &self.ranges[p as usize] {
            let first = first.clone();
            self.error(
                Diagnostic::new(
                    Code::DuplicateRange,
                    format!("the range of `{}` is given twice", name.name),
                )
                .with_primary(span.clone(), "given again here")
                .with_secondary(first, "first given here"),
            );
            return;
        }
        let range = Range { lo: l, hi: h };
        if let Some(d) = numeric::check_range(&name.name, range, &(lo.span.start..hi.span.end)) {
            self.error(d);
            return;
        }
        self.ranges[p as usize] = Some((range, span.clone()));
    }

    fn constant_bound(&mut self, e: &'a Expr) -> Option<f64> {
        match self.expr(e) {
            Value::Scalar(n) => match self.graph.as_const(n) {
                Some(c) => Some(c),
                None => {
                    self.error(
                        Diagnostic::new(Code::NonConstantRange, "a range bound must be a constant")
                            .with_primary(e.span.clone(), "depends on a parameter")
                            .with_help("bounds are numbers or constant expressions such as `2*pi`"),
                    );
                    None
                }
            },
            v @ Value::Point { .. } => {
                self.error(
                    Diagnostic::new(Code::NonConstantRange, "a range bound must be a scalar")
                        .with_primary(e.span.clone(), format!("this is a {}", v.kind())),
                );
                None
            }
            Value::Error => None,
        }
    }

    /// The solid `M` as bound at the end of the file or of `block`.
    fn finish(&mut self, file: &File, block: Option<&Ident>) -> Option<Solid> {
        // Past the graph limit the rest of the file was not checked.
        if self
            .diagnostics
            .iter()
            .any(|d| d.code == Code::GraphTooLarge)
        {
            return None;
        }
        let solid = match self.bindings.get(SOLID_NAME) {
            None => {
                let (message, span, label) = match block {
                    Some(name) => (
                        format!("the solid `{}` defines no `M`", name.name),
                        name.span.clone(),
                        "expected a line `M = ...` in this block",
                    ),
                    None => (
                        "the file defines no solid `M`".to_string(),
                        0..0,
                        "expected a line `M = ...` in this file",
                    ),
                };
                let mut d = Diagnostic::new(Code::MissingSolid, message)
                    .with_primary(span, label)
                    .with_help("add a point equation, e.g. `M = A*u + B*v + C*w + D*(1-u-v-w)`");
                // `m = …` is the likeliest slip: say so where it stands.
                if let Some(lower) = self.bindings.get("m") {
                    d = d
                        .with_secondary(lower.span.clone(), "`m` is defined here")
                        .with_help("names are case-sensitive: the solid is `M`, not `m`");
                }
                self.error(d);
                None
            }
            Some(binding) => match binding.value {
                Value::Point { xyz, weight } => Some((xyz, weight, binding.span.clone())),
                Value::Scalar(_) => {
                    let span = binding.span.clone();
                    self.error(
                        Diagnostic::new(Code::SolidNotPoint, "`M` must be a point, not a scalar")
                            .with_primary(span, "defined as a scalar")
                            .with_help("M is a point equation such as `A*u + B*~u`"),
                    );
                    None
                }
                Value::Error => None,
            },
        };
        let (point, weight, span) = solid?;
        let ranges = [0, 1, 2].map(|i| self.ranges[i].as_ref().map_or(Range::UNIT, |r| r.0));
        self.check_affine(weight, &ranges, file, span.clone());
        if self.diagnostics.has_errors() {
            return None;
        }
        let value_span = value_span(file, span);
        for d in numeric::check_point(&self.graph, &point, &ranges, &value_span) {
            self.error(d);
        }
        if !self.diagnostics.has_errors() {
            // Memoised in the graph: the Jacobian that sections, the volume
            // and intersect build later reuses them.
            let derivatives: Vec<NodeId> = Param::ALL
                .iter()
                .flat_map(|&p| point.map(|c| self.graph.derivative(c, p)))
                .collect();
            if let Some(d) =
                numeric::check_derivatives(&self.graph, &derivatives, &ranges, &value_span)
            {
                self.error(d);
            }
        }
        if self.diagnostics.has_errors() {
            return None;
        }
        let solid = Solid::new(std::mem::take(&mut self.graph), point, ranges);
        if let Some(region) = solid.folds().fold {
            self.diagnostics
                .push(fold_warning(&region, &solid, value_span));
        } else if let Some(overlap) = solid.overlap() {
            // A fold covers points twice too; its warning says so.
            self.diagnostics.push(overlap_warning(&overlap, value_span));
        }
        Some(solid)
    }

    /// Warns when the weights of the points in M do not sum to 1 everywhere.
    fn check_affine(&mut self, weight: NodeId, ranges: &[Range; 3], file: &File, name: Span) {
        if self.graph.as_const(weight) == Some(1.0) {
            return;
        }
        let samples = [0.0, 0.25, 0.5, 0.75, 1.0];
        let mut worst: Option<([f64; 3], f64)> = None;
        let tape = crate::expr::Tape::new(&self.graph, &[weight]);
        for a in samples {
            for b in samples {
                for c in samples {
                    let at = [ranges[0].lerp(a), ranges[1].lerp(b), ranges[2].lerp(c)];
                    let sum = tape.eval(at)[0];
                    let off = (sum - 1.0).abs();
                    if (off > 1e-9 || off.is_nan())
                        && worst.is_none_or(|(_, s)| off > (s - 1.0).abs())
                    {
                        worst = Some((at, sum));
                    }
                }
            }
        }
        let Some((at, sum)) = worst else { return };
        let span = value_span(file, name);
        let formula = self.graph.display(weight);
        self.diagnostics.push(
            Diagnostic::new(
                Code::NotAffine,
                "the coefficients of the points in `M` do not sum to 1",
            )
            .with_primary(span, format!("coefficients sum to {formula}"))
            .with_help(format!(
                "at u={}, v={}, w={} the sum is {sum}",
                at[0], at[1], at[2]
            ))
            .with_help(
                "point calculus needs p+q+r+s = 1 for all u, v, w; otherwise the solid \
                 moves with the origin of the coordinates",
            ),
        );
    }
}

/// W0004: M sends two parameter points far apart to one point.
fn overlap_warning(overlap: &crate::preimage::Overlap, span: Span) -> Diagnostic {
    let at = |p: [f64; 3]| format!("(u, v, w) = ({:.4}, {:.4}, {:.4})", p[0], p[1], p[2]);
    let x = overlap.point;
    Diagnostic::new(
        Code::Overlaps,
        "the solid covers part of itself twice: M is not one-to-one",
    )
    .with_primary(
        span,
        format!(
            "{} and {} both map to ({:.4}, {:.4}, {:.4})",
            at(overlap.first),
            at(overlap.second),
            x.x,
            x.y,
            x.z
        ),
    )
    .with_help(
        "a range of more than one turn, or a radius through zero: the picture is the image, \
         but ∫|det J| counts the doubled part twice; `measure` gives the image's volume beside \
         it, and `export` refuses to mesh it",
    )
    .with_help("narrow the range to one turn, or keep the radius to one sign")
}

/// The span of the value bound to the name at `name` (the name's own span
/// when there is none).
fn value_span(file: &File, name: Span) -> Span {
    fn find(statements: &[Statement], name: &Span) -> Option<Span> {
        statements.iter().find_map(|s| match s {
            Statement::Binding { name: n, value } if n.span == *name => Some(value.span.clone()),
            Statement::Solid {
                body: SolidBody::Block(body),
                ..
            }
            | Statement::Part { body, .. }
            | Statement::Repeat { body, .. } => find(body, name),
            _ => None,
        })
    }
    find(&file.statements, &name).unwrap_or(name)
}

/// W0002: det J changes sign in `region` (the box of undecided boxes).
fn fold_warning(region: &crate::folds::ParamBox, solid: &Solid, span: Span) -> Diagnostic {
    let names = ["u", "v", "w"];
    let within: Vec<String> = region
        .0
        .iter()
        .zip(solid.ranges())
        .zip(names)
        .map(|((r, whole), name)| {
            if r.lo <= whole.lo && r.hi >= whole.hi {
                format!("any {name}")
            } else {
                format!("{name} in [{:.4}, {:.4}]", r.lo, r.hi)
            }
        })
        .collect();
    Diagnostic::new(
        Code::Folds,
        "the solid folds: det ∂M/∂(u, v, w) changes sign inside the parameter box",
    )
    .with_primary(
        span,
        format!("det J changes sign for {}", within.join(", ")),
    )
    .with_help(
        "where det J changes sign the map turns back on itself: the image's boundary then \
         includes the fold surface det J = 0, which tpps draws as boundary, and faces may lie \
         inside the solid; `export` refuses to mesh it, and `measure` gives the image's \
         volume beside ∫|det J|, which counts points covered twice",
    )
    .with_help(
        "give each parameter a range over which M keeps moving one way (split the range at \
         the fold), or reparametrize",
    )
}
