//! Symbolic derivatives agree with central differences at random points, for
//! every operation of the language and for every example solid.

use crate::common;

use proptest::prelude::*;
use tpps::expr::{Graph, NodeId, Param};
use tpps::solid::Solid;

/// One expression per operation, written to stay inside each function's
/// domain for u, v, w in (0, 1).
const OPERATIONS: [&str; 22] = [
    "u + v*w",
    "u - v",
    "u*v*w",
    "u/(1 + v)",
    "(1 + u)^(v + 0.5)",
    "u^3",
    "~u^2",
    "-u^2*v",
    "~(u*v)",
    "sqrt(1 + u + v)",
    "exp(u*v)",
    "ln(1 + u*w)",
    "sin(u*v)",
    "cos(u + w)",
    "tan(0.5*u)",
    "asin(0.5*u - 0.3*v)",
    "acos(0.4*v - 0.2*w)",
    "atan(u - v)",
    "abs(u - 0.5)*v",
    "atan2(u - 0.5, v + 0.1)",
    "pow(1 + u, w)",
    "pow(u - 2, 3)",
];

/// A solid whose x is `expr` (y and z make it one with volume, E0027, for
/// every operation: det ∂M/∂(u, v, w) is ∂x/∂u − 2 ∂x/∂v).
fn scalar_solid(expr: &str) -> (Solid, NodeId) {
    let solid = common::solid(&format!("M = ({expr}, v + 2*u, w)"));
    let x = solid.point()[0];
    (solid, x)
}

/// Compares ∂f/∂p with a central difference; `f` is evaluated through the graph.
fn check_derivative(graph: &mut Graph, f: NodeId, at: [f64; 3]) -> Result<(), TestCaseError> {
    for p in Param::ALL {
        let d = graph.derivative(f, p);
        let exact = graph.eval(d, at);
        let h = 1e-6;
        let (mut lo, mut hi) = (at, at);
        lo[p as usize] -= h;
        hi[p as usize] += h;
        let numeric = (graph.eval(f, hi) - graph.eval(f, lo)) / (2.0 * h);
        let tolerance = 1e-5 * (1.0 + exact.abs());
        prop_assert!(
            (exact - numeric).abs() <= tolerance,
            "d/d{} of {} at {at:?}: exact {exact}, numeric {numeric}",
            p.name(),
            graph.display(f)
        );
    }
    Ok(())
}

fn point_in_unit_cube() -> impl Strategy<Value = [f64; 3]> {
    [0.05..0.95f64, 0.05..0.95f64, 0.05..0.95f64]
}

proptest! {
    #[test]
    fn every_operation(at in point_in_unit_cube(), which in 0..OPERATIONS.len()) {
        let expr = OPERATIONS[which];
        // abs has a kink at u = 0.5 where no difference quotient converges.
        prop_assume!(!expr.starts_with("abs") || (at[0] - 0.5).abs() > 1e-3);
        let (solid, f) = scalar_solid(expr);
        check_derivative(&mut solid.graph().clone(), f, at)?;
    }

    #[test]
    fn every_example_solid(s in 0.0..1.0f64, t in 0.0..1.0f64, r in 0.0..1.0f64) {
        for (name, source) in common::examples() {
            let solid = common::solid(&source);
            let mut graph = solid.graph().clone();
            // Sample inside each parameter's own range.
            let at = [s, t, r];
            let at = [0, 1, 2].map(|k| solid.ranges()[k].lerp(0.02 + 0.96 * at[k]));
            for c in solid.point() {
                check_derivative(&mut graph, c, at).map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
            }
        }
    }
}

#[test]
fn derivative_graphs_stay_small() {
    for (name, source) in common::examples() {
        let solid = common::solid(&source);
        let stats = solid.stats();
        assert!(
            stats.with_derivatives <= 4 * stats.m_nodes,
            "{name}: {} nodes with derivatives for {} in M",
            stats.with_derivatives,
            stats.m_nodes
        );
    }
}

#[test]
fn every_operation_is_listed() {
    // Each function name appears in the table above.
    for f in [
        "sqrt", "exp", "ln", "sin", "cos", "tan", "asin", "acos", "atan", "abs", "atan2", "pow",
    ] {
        assert!(
            OPERATIONS.iter().any(|e| e.contains(&format!("{f}("))),
            "{f}"
        );
    }
}
