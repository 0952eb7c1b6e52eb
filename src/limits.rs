//! Sizes that the check enforces and later stages rely on: one place for
//! each, so that a stage reads its bound from here, not from the stage
//! that enforces it.

/// Distinct expression nodes a solid may have while it is checked. The
/// faces and derivatives the compiler adds are bounded by `MAX_GRAPH_NODES`
/// times a small factor (`shader::MAX_COMPILED_NODES`).
pub const MAX_GRAPH_NODES: usize = 50_000;
