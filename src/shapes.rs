//! Checked scene → its distinct shapes: the solids that are one solid
//! placed by an affine map (moved, turned, scaled, mirrored) share one
//! shape, compiled once and drawn once per placement. Twelve steps of a
//! stair from one part, four columns, a row of arches: one shape each.
//!
//! The test is exact, not sampled. Each coordinate of M is written as a
//! sum of constant multiples of terms (products of the non-linear pieces
//! of the graph, compared by structure across graphs) plus a constant:
//! M = A·T(u, v, w) + b, with A a 3×k matrix of numbers. A solid is the
//! shape's first solid S = A₀·T + b₀ placed by x ↦ L·x + d when its own
//! A is L·A₀ (to rounding) and its parameter ranges are the same: then M =
//! L·(S − b₀) + b at every point, whatever the terms are. A solid whose
//! arguments enter a non-linear piece (a radius inside a square root) is a
//! shape of its own, which costs size, never a wrong picture.

use crate::expr::{BinaryFn, Graph, Node, NodeId, Param, UnaryFn};
use crate::geom::{DMat3, DVec3};
use crate::solid::Solid;
use glam::DAffine3;
use std::collections::HashMap;

/// Terms a coordinate is expanded into, at most: beyond, a product is kept
/// as one term (expanding `(a + b)^n`-like products costs more than it
/// shares).
const MAX_TERMS: usize = 64;
/// How far, relative to the coefficients, L·A₀ may stand from A: rounding
/// of the constants folded into either graph, far below what f32 shows.
const COEFFICIENT_TOLERANCE: f64 = 1e-11;

/// A solid of the scene as a placed copy of a shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// The solid's index in the scene.
    pub solid: usize,
    /// Its placement: the shape's coordinates to the solid's.
    pub placement: DAffine3,
}

/// One distinct shape of a scene and where it stands.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// The solid the shape is (the first of its instances, placed by the
    /// identity).
    pub template: usize,
    /// Every solid that is the shape placed, the template first, in scene
    /// order.
    pub instances: Vec<Instance>,
}

/// The distinct shapes of `solids`, in the order of their first solid.
pub fn distinct(solids: &[&Solid]) -> Vec<Shape> {
    let mut keys = Keys::default();
    let forms: Vec<Option<Affine>> = solids.iter().map(|s| Affine::of(s, &mut keys)).collect();
    let mut shapes: Vec<Shape> = Vec::new();
    for (k, solid) in solids.iter().enumerate() {
        let placed = forms[k].as_ref().and_then(|form| {
            shapes.iter_mut().find_map(|shape| {
                let template = solids[shape.template];
                if template.ranges() != solid.ranges() {
                    return None;
                }
                let base = forms[shape.template].as_ref()?;
                Some(shape).zip(form.placed_from(base))
            })
        });
        match placed {
            Some((shape, placement)) => shape.instances.push(Instance {
                solid: k,
                placement,
            }),
            None => shapes.push(Shape {
                template: k,
                instances: vec![Instance {
                    solid: k,
                    placement: DAffine3::IDENTITY,
                }],
            }),
        }
    }
    shapes
}

/// A structural key: equal keys are equal expressions, in any graph.
type Key = u32;

/// What a key stands for. Sums and products list their operands' keys in
/// order, so that operand order in a graph does not matter.
#[derive(Clone, PartialEq, Eq, Hash)]
enum Term {
    Const(u64),
    Param(Param),
    Unary(UnaryFn, Key),
    Binary(BinaryFn, Key, Key),
    /// The product of two terms of an expansion.
    Product(Key, Key),
}

/// The keys of terms, shared by every graph of a scene.
#[derive(Default)]
struct Keys {
    ids: HashMap<Term, Key>,
}

impl Keys {
    fn of(&mut self, term: Term) -> Key {
        let next = self.ids.len() as Key;
        *self.ids.entry(term).or_insert(next)
    }

    /// The key of node `id` of `graph` as a whole expression.
    fn node(&mut self, graph: &Graph, id: NodeId, memo: &mut HashMap<NodeId, Key>) -> Key {
        if let Some(&key) = memo.get(&id) {
            return key;
        }
        let term = match graph.node(id) {
            Node::Const(bits) => Term::Const(bits),
            Node::Param(p) => Term::Param(p),
            Node::Unary(f, a) => Term::Unary(f, self.node(graph, a, memo)),
            Node::Binary(f, a, b) => {
                let (mut x, mut y) = (self.node(graph, a, memo), self.node(graph, b, memo));
                if matches!(f, BinaryFn::Add | BinaryFn::Mul) && x > y {
                    std::mem::swap(&mut x, &mut y);
                }
                Term::Binary(f, x, y)
            }
        };
        let key = self.of(term);
        memo.insert(id, key);
        key
    }

    fn product(&mut self, a: Key, b: Key) -> Key {
        self.of(Term::Product(a.min(b), a.max(b)))
    }
}

/// An expression as a constant plus constant multiples of terms.
#[derive(Clone, Debug, Default, PartialEq)]
struct Linear {
    constant: f64,
    terms: Vec<(Key, f64)>,
}

impl Linear {
    fn constant(c: f64) -> Linear {
        Linear {
            constant: c,
            terms: Vec::new(),
        }
    }

    fn term(key: Key) -> Linear {
        Linear {
            constant: 0.0,
            terms: vec![(key, 1.0)],
        }
    }

    fn scaled(mut self, s: f64) -> Linear {
        self.constant *= s;
        for (_, c) in &mut self.terms {
            *c *= s;
        }
        self
    }

    fn plus(mut self, other: Linear) -> Linear {
        self.constant += other.constant;
        for (key, c) in other.terms {
            match self.terms.iter_mut().find(|(k, _)| *k == key) {
                Some((_, own)) => *own += c,
                None => self.terms.push((key, c)),
            }
        }
        self
    }

    fn coefficient(&self, key: Key) -> f64 {
        self.terms
            .iter()
            .find(|(k, _)| *k == key)
            .map_or(0.0, |(_, c)| *c)
    }
}

/// The expansion of one graph's nodes.
struct Expansion<'g, 'k> {
    graph: &'g Graph,
    keys: &'k mut Keys,
    memo: HashMap<NodeId, Key>,
    linear: HashMap<NodeId, Linear>,
}

impl Expansion<'_, '_> {
    fn of(&mut self, id: NodeId) -> Linear {
        if let Some(l) = self.linear.get(&id) {
            return l.clone();
        }
        let expanded = match self.graph.node(id) {
            Node::Const(bits) => Some(Linear::constant(f64::from_bits(bits))),
            Node::Unary(UnaryFn::Neg, a) => Some(self.of(a).scaled(-1.0)),
            Node::Binary(BinaryFn::Add, a, b) => Some(self.of(a).plus(self.of(b))),
            Node::Binary(BinaryFn::Sub, a, b) => Some(self.of(a).plus(self.of(b).scaled(-1.0))),
            Node::Binary(BinaryFn::Mul, a, b) => self.product(a, b),
            Node::Binary(BinaryFn::Div, a, b) => {
                self.graph.as_const(b).map(|c| self.of(a).scaled(1.0 / c))
            }
            _ => None,
        };
        let l = expanded.unwrap_or_else(|| {
            let key = self.keys.node(self.graph, id, &mut self.memo);
            Linear::term(key)
        });
        self.linear.insert(id, l.clone());
        l
    }

    /// `a·b` multiplied out, or None where that gives too many terms.
    fn product(&mut self, a: NodeId, b: NodeId) -> Option<Linear> {
        let (x, y) = (self.of(a), self.of(b));
        if (x.terms.len() + 1) * (y.terms.len() + 1) > MAX_TERMS {
            return None;
        }
        let mut out = Linear::constant(x.constant * y.constant);
        for &(kx, cx) in &x.terms {
            out = out.plus(Linear::term(kx).scaled(cx * y.constant));
            for &(ky, cy) in &y.terms {
                let key = self.keys.product(kx, ky);
                out = out.plus(Linear::term(key).scaled(cx * cy));
            }
        }
        for &(ky, cy) in &y.terms {
            out = out.plus(Linear::term(ky).scaled(cy * x.constant));
        }
        Some(out)
    }
}

/// A solid's M as A·T + b.
struct Affine {
    coordinates: [Linear; 3],
}

impl Affine {
    /// The expansion of `solid`'s M, or None where a coefficient is not
    /// finite.
    fn of(solid: &Solid, keys: &mut Keys) -> Option<Affine> {
        let mut expansion = Expansion {
            graph: solid.graph(),
            keys,
            memo: HashMap::new(),
            linear: HashMap::new(),
        };
        let coordinates = solid.point().map(|c| expansion.of(c));
        let finite = coordinates
            .iter()
            .all(|l| l.constant.is_finite() && l.terms.iter().all(|(_, c)| c.is_finite()));
        finite.then_some(Affine { coordinates })
    }

    /// The placement that takes `base` to this solid, where there is one.
    fn placed_from(&self, base: &Affine) -> Option<DAffine3> {
        let mut keys: Vec<Key> = Vec::new();
        for l in self.coordinates.iter().chain(&base.coordinates) {
            for &(k, _) in &l.terms {
                if !keys.contains(&k) {
                    keys.push(k);
                }
            }
        }
        let rows = |form: &Affine| -> Vec<[f64; 3]> {
            keys.iter()
                .map(|&k| form.coordinates.each_ref().map(|l| l.coefficient(k)))
                .collect()
        };
        // Columns of Aᵀ: a row per term, a column per coordinate.
        let (own, from) = (rows(self), rows(base));
        // L = A A₀ᵀ (A₀ A₀ᵀ)⁻¹, where A₀ has rank 3.
        let mut gram = DMat3::ZERO;
        let mut cross = DMat3::ZERO;
        for (a, a0) in own.iter().zip(&from) {
            let (a, a0) = (DVec3::from(*a), DVec3::from(*a0));
            gram += outer(a0, a0);
            cross += outer(a, a0);
        }
        let scale = gram
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        if scale == 0.0 || gram.determinant().abs() <= 1e-12 * scale.powi(3) {
            return None;
        }
        let linear = cross * gram.inverse();
        let size = own
            .iter()
            .flatten()
            .chain(from.iter().flatten())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let fits = own.iter().zip(&from).all(|(a, a0)| {
            let off = linear * DVec3::from(*a0) - DVec3::from(*a);
            off.abs().max_element() <= COEFFICIENT_TOLERANCE * size
        });
        let det = linear.determinant();
        let norm = linear
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        if !fits || !det.is_finite() || det.abs() <= 1e-12 * norm.powi(3) {
            return None;
        }
        let constant = |form: &Affine| DVec3::from(form.coordinates.each_ref().map(|l| l.constant));
        let offset = constant(self) - linear * constant(base);
        Some(DAffine3::from_mat3_translation(linear, offset))
    }
}

/// a bᵀ.
fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(source: &str) -> Vec<Shape> {
        let scene = crate::check_scene(source).expect("checks");
        let solids: Vec<&Solid> = scene.solids.iter().map(|s| &s.solid).collect();
        distinct(&solids)
    }

    /// M of the solid `k` of `source` at (u, v, w).
    fn point(source: &str, k: usize, at: [f64; 3]) -> DVec3 {
        let scene = crate::check_scene(source).expect("checks");
        let solid = &scene.solids[k].solid;
        let tape = solid.point_tape();
        let (mut scratch, mut out) = (Vec::new(), [0.0; 3]);
        tape.eval_into(at, &mut scratch, &mut out);
        DVec3::from(out)
    }

    #[test]
    fn moved_scaled_and_turned_copies_share_a_shape() {
        let source = "part block(x, h) { M = (x + u, 2*v, h*w) }
            part ring(x, t) {
                M = (x + (1 + u)*cos(2*pi*v)*cos(t) - w*sin(t), (1 + u)*sin(2*pi*v), (1 + u)*cos(2*pi*v)*sin(t) + w*cos(t))
            }
            solid a = block(0, 1)
            solid b = block(3, 2.5)
            solid c = ring(0, 0)
            solid d = block(-1, -1)
            solid e = ring(5, 0.7)";
        let shapes = scene(source);
        let solids: Vec<Vec<usize>> = shapes
            .iter()
            .map(|s| s.instances.iter().map(|i| i.solid).collect())
            .collect();
        assert_eq!(solids, vec![vec![0, 1, 3], vec![2, 4]]);
        // Each placement takes its template's points onto the solid's.
        for shape in &shapes {
            for instance in &shape.instances {
                for at in [[0.1, 0.2, 0.3], [0.9, 0.5, 0.7], [0.4, 0.8, 0.05]] {
                    let placed =
                        instance
                            .placement
                            .transform_point3(point(source, shape.template, at));
                    let own = point(source, instance.solid, at);
                    assert!((placed - own).length() < 1e-12, "{placed} {own}");
                }
            }
        }
        // The mirrored block (h = -1) is placed with a negative determinant.
        assert!(shapes[0].instances[2].placement.matrix3.determinant() < 0.0);
    }

    /// `solid` placed by `map`, built on its own graph as a part's call
    /// would build it: each coordinate L·M + d from M's nodes.
    fn placed(solid: &Solid, map: &DAffine3) -> Solid {
        let mut graph = solid.graph().clone();
        let m = solid.point();
        let l = map.matrix3;
        let point = [0, 1, 2].map(|r| {
            let mut sum = graph.constant(map.translation[r]);
            for (c, &node) in m.iter().enumerate() {
                let factor = graph.constant(l.col(c)[r]);
                let term = graph.mul(factor, node);
                sum = graph.add(sum, term);
            }
            sum
        });
        Solid::new(graph, point, solid.ranges())
    }

    /// Every example, moved, turned, scaled and mirrored, is found to be
    /// the example placed, by the placement it was given; no two examples
    /// are taken for one.
    #[test]
    fn every_example_placed_is_its_shape_and_no_two_examples_are_one() {
        let examples = crate::example_solids();
        let turn = glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 2.0).normalize(), 0.7);
        let maps = [
            DAffine3::from_translation(DVec3::new(3.0, -1.0, 2.5)),
            DAffine3::from_scale_rotation_translation(DVec3::new(2.0, 0.5, 1.5), turn, DVec3::X),
            DAffine3::from_scale(DVec3::new(-1.0, 1.0, 3.0)),
        ];
        for (path, solid) in &examples {
            let copies: Vec<Solid> = maps.iter().map(|m| placed(solid, m)).collect();
            let all: Vec<&Solid> = std::iter::once(solid).chain(&copies).collect();
            let shapes = distinct(&all);
            assert_eq!(shapes.len(), 1, "{}: {shapes:?}", path.display());
            for (instance, map) in shapes[0].instances[1..].iter().zip(&maps) {
                let off = (instance.placement.to_cols_array_2d().concat().iter())
                    .zip(map.to_cols_array_2d().concat().iter())
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(
                    off < 1e-9,
                    "{}: {:?} against {map:?}",
                    path.display(),
                    instance.placement
                );
            }
        }
        let all: Vec<&Solid> = examples.iter().map(|(_, s)| s).collect();
        assert_eq!(distinct(&all).len(), examples.len());
    }

    #[test]
    fn shapes_that_differ_beyond_a_placement_stay_apart() {
        // Another radius inside a non-linear piece; another range; another
        // exponent.
        let source = "part tube(r) { M = (sqrt(r + u)*cos(2*pi*v), sqrt(r + u)*sin(2*pi*v), w) }
            solid a = tube(1)
            solid b = tube(2)
            solid c { param v in [0, 0.5]\n M = (sqrt(1 + u)*cos(2*pi*v), sqrt(1 + u)*sin(2*pi*v), w) }
            solid d { M = (u, v^2, w) }
            solid e { M = (u, v^3, w) }";
        let shapes = scene(source);
        assert_eq!(shapes.len(), 5, "{shapes:?}");
    }
}
