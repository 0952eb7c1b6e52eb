//! Expression graph → the body of one naga IR function.
//!
//! Every graph node reachable from the outputs becomes exactly one IR
//! expression (so common subexpressions are computed once), appended in the
//! graph's topological order. Literals and arguments come first, since naga
//! treats them as emitted at the start of the function; everything computed
//! is covered by a single `Emit` range, followed by the `Return`.
//!
//! The back ends write an unnamed expression used once inline, so a deep
//! graph would become one deeply nested expression: naga's writers recurse
//! on it (a stack overflow at a few thousand levels), and the parsers of
//! WGSL and GLSL (naga's, a browser's, glslang) refuse it far sooner. Every
//! expression shared or nested [`MAX_INLINE_DEPTH`] deep is therefore named,
//! and the text holds a `let` for it.

use crate::expr::{BinaryFn, Graph, Node, NodeId, Param, UnaryFn};
use naga::{
    BinaryOperator, Block, Expression, Function, Handle, Literal, MathFunction, Span, Statement,
    Type, TypeInner, UnaryOperator, UniqueArena,
};
use std::collections::HashMap;

/// How deep an expression of the generated code may nest before it is
/// named: far below the parsers' limits (naga's WGSL front end gives up near
/// 190 nested sums, browsers' sooner), and deep enough that a short
/// formula is still written as one line.
pub const MAX_INLINE_DEPTH: usize = 16;

/// Sizes of one generated function, for `tpps compile --stats`.
#[derive(Clone, Debug, PartialEq)]
pub struct FunctionStats {
    /// The function's name in the module.
    pub name: String,
    /// Nodes the outputs would have as separate trees (no sharing).
    pub tree_nodes: u64,
    /// Distinct graph nodes after hash-consing (common subexpressions once).
    pub graph_nodes: usize,
    /// Expressions in the function's IR.
    pub ir_expressions: usize,
}

/// Replaces `function`'s body by the computation of `outputs`, composed into
/// the function's declared result type (a vec3, or a struct of vec3s), with
/// its arguments standing for `params` in order.
pub fn lower(
    graph: &Graph,
    outputs: &[NodeId],
    params: &[Param],
    function: &mut Function,
    types: &UniqueArena<Type>,
) -> FunctionStats {
    let result_ty = function.result.as_ref().expect("stub has a result").ty;
    let order = graph.reachable(outputs);

    function.expressions.clear();
    function.named_expressions.clear();
    function.local_variables.clear();
    let mut body = Block::new();
    let exprs = &mut function.expressions;

    let mut handle: HashMap<NodeId, Handle<Expression>> = HashMap::new();
    // Pre-emitted: arguments and literals. A constant that is not finite in
    // f32 (a face that substitutes into sqrt(-1), ln(0), exp(1000)) cannot be
    // a literal; it is computed below from the first argument instead.
    let f32_of = |id: NodeId| graph.as_const(id).map(|c| c as f32);
    let non_finite = order
        .iter()
        .any(|&id| f32_of(id).is_some_and(|c| !c.is_finite()));
    let first_argument =
        non_finite.then(|| exprs.append(Expression::FunctionArgument(0), Span::UNDEFINED));
    for &id in &order {
        let e = match graph.node(id) {
            Node::Const(bits) if (f64::from_bits(bits) as f32).is_finite() => {
                Expression::Literal(Literal::F32(f64::from_bits(bits) as f32))
            }
            Node::Param(p) if first_argument.is_some() && params.first() == Some(&p) => {
                handle.insert(id, first_argument.expect("checked"));
                continue;
            }
            Node::Param(p) => {
                let index = params
                    .iter()
                    .position(|&q| q == p)
                    .expect("a face depends only on its free parameters");
                Expression::FunctionArgument(index as u32)
            }
            _ => continue,
        };
        handle.insert(id, exprs.append(e, Span::UNDEFINED));
    }
    // 1.0, for x^-n = 1/x^n, a real power's x^0 (the graph folds the
    // others') and ±inf = ±1/0, only where needed.
    let one = (non_finite
        || order.iter().any(|&id| matches!(graph.node(id), Node::Binary(BinaryFn::Pow | BinaryFn::RealPow, _, b) if integer_exponent(graph, b).is_some_and(|n| n <= 0))))
    .then(|| exprs.append(Expression::Literal(Literal::F32(1.0)), Span::UNDEFINED));

    // 0.0, for the sign test of a real power's base, only where needed.
    let zero = order
        .iter()
        .any(|&id| matches!(graph.node(id), Node::Binary(f @ (BinaryFn::Pow | BinaryFn::RealPow), a, b) if (f == BinaryFn::RealPow || integer_exponent(graph, b).is_none()) && !graph.as_const(a).is_some_and(|c| c >= 0.0)))
        .then(|| exprs.append(Expression::Literal(Literal::F32(0.0)), Span::UNDEFINED));

    let start = exprs.len();
    let mut squares = HashMap::new();
    for &id in &order {
        let h = match graph.node(id) {
            Node::Const(bits) if !(f64::from_bits(bits) as f32).is_finite() => {
                let (a, one) = (
                    first_argument.expect("made above"),
                    one.expect("made above"),
                );
                non_finite_value(exprs, f64::from_bits(bits) as f32, a, one)
            }
            Node::Const(_) | Node::Param(_) => continue,
            Node::Unary(f, a) => unary(exprs, f, handle[&a]),
            Node::Binary(f @ (BinaryFn::Pow | BinaryFn::RealPow), a, b) => {
                let (x, y) = (handle[&a], handle[&b]);
                let integer = integer_exponent(graph, b);
                // An integer exponent multiplies (exact, where pow is not),
                // a real power's too.
                let power = match integer {
                    Some(0) => one.expect("made above"),
                    Some(n) => integer_power(exprs, &mut squares, x, n, one),
                    None => math(exprs, MathFunction::Pow, x, Some(y)),
                };
                let real = f == BinaryFn::RealPow || integer.is_none();
                match graph.as_const(a) {
                    // A positive constant base needs no sign test.
                    Some(c) if c >= 0.0 => power,
                    _ if !real => power,
                    constant => {
                        let z = if constant.is_some() { y } else { x };
                        nan_where_negative(exprs, x, power, z, zero.expect("made above"))
                    }
                }
            }
            Node::Binary(f, a, b) => binary(exprs, f, handle[&a], handle[&b]),
        };
        handle.insert(id, h);
    }
    let mut next = outputs.iter().map(|o| handle[o]);
    let value = compose(exprs, types, result_ty, &mut next);
    body.push(Statement::Emit(exprs.range_from(start)), Span::UNDEFINED);
    body.push(Statement::Return { value: Some(value) }, Span::UNDEFINED);
    function.body = body;
    name_shared_and_deep(function, start, value);

    FunctionStats {
        name: function.name.clone().unwrap_or_default(),
        tree_nodes: tree_size(graph, &order, outputs),
        graph_nodes: order.len(),
        ir_expressions: function.expressions.len(),
    }
}

/// Builds a value of type `ty` from the outputs in order.
fn compose(
    exprs: &mut naga::Arena<Expression>,
    types: &UniqueArena<Type>,
    ty: Handle<Type>,
    next: &mut impl Iterator<Item = Handle<Expression>>,
) -> Handle<Expression> {
    let components = match types[ty].inner {
        TypeInner::Vector { size, .. } => (0..size as usize)
            .map(|_| next.next().expect("enough outputs"))
            .collect(),
        TypeInner::Struct { ref members, .. } => members
            .iter()
            .map(|m| compose(exprs, types, m.ty, next))
            .collect(),
        ref other => unreachable!("stub results are vectors or structs of them, not {other:?}"),
    };
    exprs.append(Expression::Compose { ty, components }, Span::UNDEFINED)
}

fn math(
    exprs: &mut naga::Arena<Expression>,
    fun: MathFunction,
    arg: Handle<Expression>,
    arg1: Option<Handle<Expression>>,
) -> Handle<Expression> {
    exprs.append(
        Expression::Math {
            fun,
            arg,
            arg1,
            arg2: None,
            arg3: None,
        },
        Span::UNDEFINED,
    )
}

fn unary(
    exprs: &mut naga::Arena<Expression>,
    f: UnaryFn,
    a: Handle<Expression>,
) -> Handle<Expression> {
    let fun = match f {
        UnaryFn::Neg => {
            return exprs.append(
                Expression::Unary {
                    op: UnaryOperator::Negate,
                    expr: a,
                },
                Span::UNDEFINED,
            )
        }
        UnaryFn::Sqrt => MathFunction::Sqrt,
        UnaryFn::Exp => MathFunction::Exp,
        UnaryFn::Ln => MathFunction::Log,
        UnaryFn::Sin => MathFunction::Sin,
        UnaryFn::Cos => MathFunction::Cos,
        UnaryFn::Tan => MathFunction::Tan,
        UnaryFn::Asin => MathFunction::Asin,
        UnaryFn::Acos => MathFunction::Acos,
        UnaryFn::Atan => MathFunction::Atan,
        UnaryFn::Abs => MathFunction::Abs,
        UnaryFn::Sign => MathFunction::Sign,
    };
    math(exprs, fun, a, None)
}

fn binary(
    exprs: &mut naga::Arena<Expression>,
    f: BinaryFn,
    a: Handle<Expression>,
    b: Handle<Expression>,
) -> Handle<Expression> {
    let op = match f {
        BinaryFn::Add => BinaryOperator::Add,
        BinaryFn::Sub => BinaryOperator::Subtract,
        BinaryFn::Mul => BinaryOperator::Multiply,
        BinaryFn::Div => BinaryOperator::Divide,
        BinaryFn::Atan2 => return math(exprs, MathFunction::Atan2, a, Some(b)),
        BinaryFn::Pow | BinaryFn::RealPow => return math(exprs, MathFunction::Pow, a, Some(b)),
    };
    exprs.append(
        Expression::Binary {
            op,
            left: a,
            right: b,
        },
        Span::UNDEFINED,
    )
}

fn mul(
    exprs: &mut naga::Arena<Expression>,
    a: Handle<Expression>,
    b: Handle<Expression>,
) -> Handle<Expression> {
    binary(exprs, BinaryFn::Mul, a, b)
}

/// NaN or ±infinity at run time, as (a − a)/(a − a) or ±1/(a − a): WGSL
/// has no literal for them, and a constant expression may not produce them.
fn non_finite_value(
    exprs: &mut naga::Arena<Expression>,
    value: f32,
    a: Handle<Expression>,
    one: Handle<Expression>,
) -> Handle<Expression> {
    let zero = binary(exprs, BinaryFn::Sub, a, a);
    if value.is_nan() {
        return binary(exprs, BinaryFn::Div, zero, zero);
    }
    let infinity = binary(exprs, BinaryFn::Div, one, zero);
    if value > 0.0 {
        infinity
    } else {
        unary(exprs, UnaryFn::Neg, infinity)
    }
}

/// The exponent of a power that is written out as multiplications: every
/// constant integer one, so that an integer power means what it means on
/// the CPU (`powi`), for a negative base too, where WGSL's `pow` is
/// undefined. Repeated squaring keeps it to at most 62 products.
fn integer_exponent(graph: &Graph, exponent: NodeId) -> Option<i32> {
    graph
        .as_const(exponent)
        .filter(|&n| crate::expr::is_integer_exponent(n))
        .map(|n| n as i32)
}

/// A real power x^y (`power`): NaN for a negative x, as on the CPU
/// ([`crate::expr::real_pow`]), where WGSL leaves `pow` undefined. The NaN
/// is (z − z)/(z − z) of an operand z that is not constant (x, or y where x
/// is a constant), since a constant expression may not be NaN.
fn nan_where_negative(
    exprs: &mut naga::Arena<Expression>,
    x: Handle<Expression>,
    power: Handle<Expression>,
    z: Handle<Expression>,
    zero: Handle<Expression>,
) -> Handle<Expression> {
    let negative = exprs.append(
        Expression::Binary {
            op: BinaryOperator::Less,
            left: x,
            right: zero,
        },
        Span::UNDEFINED,
    );
    let z_minus_z = binary(exprs, BinaryFn::Sub, z, z);
    let nan = binary(exprs, BinaryFn::Div, z_minus_z, z_minus_z);
    exprs.append(
        Expression::Select {
            condition: negative,
            accept: nan,
            reject: power,
        },
        Span::UNDEFINED,
    )
}

/// x^n by repeated squaring; a negative n divides `one` by x^|n|. The
/// squares x², x⁴, … of each base are kept in `squares` and shared by all
/// its powers: a polynomial's u, u², …, u²⁴⁹ cost one square each, not one
/// chain each.
fn integer_power(
    exprs: &mut naga::Arena<Expression>,
    squares: &mut HashMap<Handle<Expression>, Vec<Handle<Expression>>>,
    x: Handle<Expression>,
    n: i32,
    one: Option<Handle<Expression>>,
) -> Handle<Expression> {
    let known = squares.entry(x).or_insert_with(|| vec![x]);
    let mut result: Option<Handle<Expression>> = None;
    let mut k = n.unsigned_abs();
    let mut bit = 0;
    while k > 0 {
        if bit == known.len() {
            let last = *known.last().expect("holds x");
            known.push(mul(exprs, last, last));
        }
        if k & 1 == 1 {
            let square = known[bit];
            result = Some(match result {
                None => square,
                Some(r) => mul(exprs, r, square),
            });
        }
        k >>= 1;
        bit += 1;
    }
    // x^0 never reaches here: the graph folds it to 1.
    let positive = result.expect("the exponent is not zero");
    match one {
        Some(one) if n < 0 => binary(exprs, BinaryFn::Div, one, positive),
        _ => positive,
    }
}

/// Names every computed expression from `start` on that is used more than
/// once (computed once, then read) or that would nest [`MAX_INLINE_DEPTH`]
/// deep inline, `s0`, `s1`, … in order. Arena order is topological, so one
/// pass finds each expression's inline depth from its operands'.
fn name_shared_and_deep(function: &mut Function, start: usize, result: Handle<Expression>) {
    let exprs = &function.expressions;
    let mut uses = vec![0usize; exprs.len()];
    uses[result.index()] += 1;
    for (_, e) in exprs.iter() {
        for operand in operands(e) {
            uses[operand.index()] += 1;
        }
    }
    // How deep each expression nests where it is written; 0 for a name.
    let mut depth = vec![0usize; exprs.len()];
    let mut named = Vec::new();
    for (h, e) in exprs.iter().skip(start) {
        let d = 1 + operands(e)
            .into_iter()
            .map(|o| depth[o.index()])
            .max()
            .unwrap_or(0);
        let is_result = h == result;
        if !is_result && (uses[h.index()] > 1 || d >= MAX_INLINE_DEPTH) {
            named.push(h);
        } else {
            depth[h.index()] = d;
        }
    }
    for (k, h) in named.into_iter().enumerate() {
        function.named_expressions.insert(h, format!("s{k}"));
    }
}

/// The expressions an expression of the lowered code reads.
fn operands(e: &Expression) -> Vec<Handle<Expression>> {
    match e {
        Expression::Unary { expr, .. } => vec![*expr],
        Expression::Binary { left, right, .. } => vec![*left, *right],
        Expression::Math { arg, arg1, .. } => std::iter::once(*arg).chain(*arg1).collect(),
        Expression::Compose { components, .. } => components.clone(),
        Expression::Select {
            condition,
            accept,
            reject,
        } => vec![*condition, *accept, *reject],
        _ => Vec::new(),
    }
}

/// The node count of the outputs written out as trees, without sharing.
fn tree_size(graph: &Graph, order: &[NodeId], outputs: &[NodeId]) -> u64 {
    let mut size: HashMap<NodeId, u64> = HashMap::new();
    for &id in order {
        let s = match graph.node(id) {
            Node::Unary(_, a) => 1 + size[&a],
            Node::Binary(_, a, b) => (1 + size[&a]).saturating_add(size[&b]),
            _ => 1,
        };
        size.insert(id, s);
    }
    outputs
        .iter()
        .fold(0u64, |acc, o| acc.saturating_add(size[o]))
}
