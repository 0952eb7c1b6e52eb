//! The plan's enclosure trees as the shader reads them: every searched
//! surface's tree (`plan::enclosure`), its nodes one after another in one
//! array of [`TreeNode`]s (the skeleton's `tree` storage buffer), each
//! surface's root at the index its entry of the surface table names. The
//! bounds are rounded outward to f32, so the shader's culling stays an
//! inclusion up to its own arithmetic's rounding (`F32_SLACK`).

use super::edit::Value;
use crate::expr::interval::Interval;
use crate::plan::{BoundaryPlan, FaceKind, Surface};

/// One node as the skeleton's `TreeNode` lays it out (std430: each vec3
/// on 16 bytes, the u32 after it in its fourth word).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TreeNode {
    /// The low corner of the box of (a, b) the bounds hold over
    /// (`Patch::search`).
    pub lo: [f32; 2],
    /// Its high corner.
    pub hi: [f32; 2],
    /// M's lower bounds over the box.
    pub bounds_lo: [f32; 3],
    /// The index of its first half (the second follows), 0 for a leaf.
    pub first: u32,
    /// M's upper bounds over the box.
    pub bounds_hi: [f32; 3],
    /// 1 where every bound is finite and M is defined over the whole box.
    pub sound: u32,
    /// M at the box's middle.
    pub point: [f32; 3],
    /// The surface's index in the plan (the search walks every surface's
    /// tree at once).
    pub face: u32,
    /// ∂M/∂a's lower bounds over the box.
    pub d_a_lo: [f32; 3],
    pad_a_lo: f32,
    /// ∂M/∂a's upper bounds.
    pub d_a_hi: [f32; 3],
    pad_a_hi: f32,
    /// ∂M/∂b's lower bounds.
    pub d_b_lo: [f32; 3],
    pad_b_lo: f32,
    /// ∂M/∂b's upper bounds.
    pub d_b_hi: [f32; 3],
    pad_b_hi: f32,
}

/// The largest magnitude a bound keeps: farther ones (a pole's, an
/// undefined part's) are clamped to it, so the shader's arithmetic stays
/// finite (WGSL may assume it is): a span of t from such a bound, divided
/// by a direction component of at least `1 / BOUND_LIMIT`, is still an f32.
pub const BOUND_LIMIT: f32 = 1e18;

/// Whether a surface's roots are found over its tree (the others have
/// closed forms, or no roots).
pub fn searched(surface: &Surface) -> bool {
    matches!(surface.kind, FaceKind::Curved | FaceKind::Flat)
}

/// Nodes a standalone shader bakes, at most, over all its surfaces: it
/// has no buffer, and holds them as a private array of its own. Each
/// searched surface keeps the first of its tree (the top levels: the tree
/// is breadth first); below them its rays subdivide the leaves. Few:
/// lavapipe drew the ShaderToy tests' pictures in seconds with 12 and took
/// over five minutes with 24 (its compile of the larger array).
pub const STANDALONE_NODES: usize = 12;

/// The nodes of every searched surface of `plan`, the first at index
/// `base` of the buffer they go in (a scene's shapes share one), and the
/// index of each surface's root (0 for a surface that is not searched).
/// With `limit`, each surface keeps only that many of its first nodes, a
/// node whose halves are cut off becoming a leaf.
pub fn pack(plan: &BoundaryPlan, base: u32, limit: Option<usize>) -> (Vec<TreeNode>, Vec<u32>) {
    let mut nodes = Vec::new();
    let roots = (0..)
        .zip(&plan.surfaces)
        .map(|(face, surface)| {
            if !searched(surface) || surface.tree.nodes.is_empty() {
                return 0;
            }
            let offset = base + nodes.len() as u32;
            let kept = limit.map_or(surface.tree.nodes.len(), |n| {
                n.clamp(1, surface.tree.nodes.len())
            });
            let inside = |c: &u32| (*c as usize) + 1 < kept;
            nodes.extend(surface.tree.nodes[..kept].iter().map(|node| {
                let patch = &node.patch;
                let lo = |xs: &[Interval; 3]| xs.map(|x| down(x.lo));
                let hi = |xs: &[Interval; 3]| xs.map(|x| up(x.hi));
                // An inner node's leaves' bounds together; a node the cut
                // makes a leaf is searched over its whole box, its own.
                let first = node.children.filter(inside);
                let bounds = match first {
                    Some(_) => &node.hull,
                    None => &patch.bounds,
                };
                TreeNode {
                    lo: patch.search.map(|r| r.lo as f32),
                    hi: patch.search.map(|r| r.hi as f32),
                    bounds_lo: lo(bounds),
                    first: first.map_or(0, |c| offset + c),
                    bounds_hi: hi(bounds),
                    sound: u32::from(patch.is_sound()),
                    point: patch.point.as_vec3().to_array().map(clamp),
                    face,
                    d_a_lo: lo(&patch.partials[0]),
                    d_a_hi: hi(&patch.partials[0]),
                    d_b_lo: lo(&patch.partials[1]),
                    d_b_hi: hi(&patch.partials[1]),
                    ..TreeNode::default()
                }
            }));
            offset
        })
        .collect();
    (nodes, roots)
}

/// A node's fields as the skeleton's `TreeNode` names them, for a baked
/// array.
pub(crate) fn fields(node: &TreeNode) -> Vec<(&'static str, Value)> {
    let v = |xs: &[f32]| Value::Vector(xs.iter().map(|&x| f64::from(x)).collect());
    vec![
        ("lo", v(&node.lo)),
        ("hi", v(&node.hi)),
        ("bounds_lo", v(&node.bounds_lo)),
        ("first", Value::Number(f64::from(node.first))),
        ("bounds_hi", v(&node.bounds_hi)),
        ("sound", Value::Number(f64::from(node.sound))),
        ("point", v(&node.point)),
        ("face", Value::Number(f64::from(node.face))),
        ("d_a_lo", v(&node.d_a_lo)),
        ("d_a_hi", v(&node.d_a_hi)),
        ("d_b_lo", v(&node.d_b_lo)),
        ("d_b_hi", v(&node.d_b_hi)),
    ]
}

/// `x` in f32, clamped to ±`BOUND_LIMIT` (NaN to the limit too).
fn clamp(x: f32) -> f32 {
    if x.is_nan() {
        BOUND_LIMIT
    } else {
        x.clamp(-BOUND_LIMIT, BOUND_LIMIT)
    }
}

/// The largest f32 at most `x`, clamped (an undefined lower bound is the
/// lowest).
fn down(x: f64) -> f32 {
    if x.is_nan() {
        return -BOUND_LIMIT;
    }
    let r = x as f32;
    clamp(if f64::from(r) > x { r.next_down() } else { r })
}

/// The smallest f32 at least `x`, clamped (an undefined upper bound is the
/// highest).
fn up(x: f64) -> f32 {
    if x.is_nan() {
        return BOUND_LIMIT;
    }
    let r = x as f32;
    clamp(if f64::from(r) < x { r.next_up() } else { r })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Outward rounding: the f32 bounds hold the f64 ones they come from
    /// (checked in f64, exactly), and stay within one ulp of them.
    #[test]
    fn bounds_round_outward() {
        for x in [0.1, -0.1, 1.0 / 3.0, -2.5e-7, 123456.789, 1e-40] {
            let (lo, hi) = (down(x), up(x));
            assert!(f64::from(lo) <= x && x <= f64::from(hi), "{x}");
            assert!(lo.next_up() >= hi.next_down(), "{x}: {lo} {hi}");
        }
        assert_eq!(down(f64::NEG_INFINITY), -BOUND_LIMIT);
        assert_eq!(up(f64::NAN), BOUND_LIMIT);
    }

    /// The packed trees are the plan's, node for node, with each surface's
    /// root where its index says and each node's halves where `first`
    /// says: checked against the f64 tree (the halves' boxes are the
    /// parent's box halved, so a wrong index shows).
    #[test]
    fn packing_keeps_the_trees() {
        let source =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/ball.tpps"));
        let solid = crate::check_source(&source.unwrap()).unwrap().solid;
        let plan = BoundaryPlan::of(&solid);
        let base = 7;
        let (nodes, roots) = pack(&plan, base, None);
        let mut packed = 0;
        for (surface, &root) in plan.surfaces.iter().zip(&roots) {
            if !searched(surface) {
                assert_eq!(root, 0);
                continue;
            }
            let tree = &surface.tree.nodes;
            packed += tree.len();
            for (k, node) in tree.iter().enumerate() {
                let gpu = &nodes[(root - base) as usize + k];
                assert_eq!(gpu.sound == 1, node.patch.is_sound());
                // An inner node's bounds are its leaves' together.
                let bounds = match node.children {
                    Some(_) => &node.hull,
                    None => &node.patch.bounds,
                };
                for (axis, b) in bounds.iter().enumerate() {
                    if b.is_sound() {
                        assert!(f64::from(gpu.bounds_lo[axis]) <= b.lo);
                        assert!(f64::from(gpu.bounds_hi[axis]) >= b.hi);
                    }
                }
                match node.children {
                    Some(c) => {
                        assert_eq!(gpu.first, root + c);
                        let child = &tree[c as usize];
                        let first_halves =
                            [0, 1].map(|axis| crate::plan::enclosure::halves(node.ab, axis)[0]);
                        assert!(first_halves.contains(&child.ab));
                    }
                    None => assert_eq!(gpu.first, 0),
                }
            }
        }
        assert!(packed > 0, "the ball has curved faces");
        assert_eq!(nodes.len(), packed);
    }

    /// The Rust `TreeNode` is the skeleton's, byte for byte: naga's layout
    /// of the WGSL struct (size and every member's offset) against Rust's
    /// offsets of the same fields, so a buffer written from Rust reads
    /// back field for field in the shader.
    #[test]
    fn tree_nodes_lay_out_as_the_skeleton_reads_them() {
        use std::mem::{offset_of, size_of};
        let (size, members) = crate::shader::skeleton_layout("TreeNode");
        assert_eq!(size, size_of::<TreeNode>());
        let rust = [
            ("lo", offset_of!(TreeNode, lo)),
            ("hi", offset_of!(TreeNode, hi)),
            ("bounds_lo", offset_of!(TreeNode, bounds_lo)),
            ("first", offset_of!(TreeNode, first)),
            ("bounds_hi", offset_of!(TreeNode, bounds_hi)),
            ("sound", offset_of!(TreeNode, sound)),
            ("point", offset_of!(TreeNode, point)),
            ("face", offset_of!(TreeNode, face)),
            ("d_a_lo", offset_of!(TreeNode, d_a_lo)),
            ("d_a_hi", offset_of!(TreeNode, d_a_hi)),
            ("d_b_lo", offset_of!(TreeNode, d_b_lo)),
            ("d_b_hi", offset_of!(TreeNode, d_b_hi)),
        ];
        let rust: Vec<(String, usize)> = rust.iter().map(|&(n, o)| (n.to_string(), o)).collect();
        assert_eq!(members, rust);
    }

    /// The shader's stacks hold the deepest search, read from the
    /// skeleton's constants: the nodes waiting, at most the roots of the
    /// other searched surfaces (five of six) and one farther half for each
    /// level of the path down the tree (2 · MAX_LEVEL halvings, the nearer
    /// half is taken at once); the parts of a leaf waiting, one
    /// waiting half for each of the ray's halvings (SHADER_RAY_LEVELS, or
    /// STANDALONE_RAY_LEVELS in a standalone shader), and the one taken.
    #[test]
    fn the_shader_stacks_hold_the_deepest_search() {
        let module = naga::front::wgsl::parse_str(crate::shader::SKELETON).unwrap();
        let size = |name: &str| {
            let (_, constant) = module
                .constants
                .iter()
                .find(|(_, c)| c.name.as_deref() == Some(name))
                .unwrap_or_else(|| panic!("the skeleton has {name}"));
            let naga::Expression::Literal(naga::Literal::U32(size)) =
                module.global_expressions[constant.init]
            else {
                panic!("{name} is a u32 literal");
            };
            size
        };
        let nodes =
            crate::solid::FaceId::ALL.len() as u32 - 1 + 2 * crate::plan::enclosure::MAX_LEVEL;
        assert!(size("NODE_STACK") >= nodes, "{nodes} nodes");
        use crate::tuning::exact_method::{SHADER_RAY_LEVELS, STANDALONE_RAY_LEVELS};
        let halvings = SHADER_RAY_LEVELS.max(STANDALONE_RAY_LEVELS) + 1;
        assert!(size("PART_STACK") >= halvings, "{halvings} parts");
    }
}
