//! The fold surface of a folded map as a boundary surface: where det J = 0
//! inside the parameter box (`folds` finds the region), the image turns
//! back on itself and its boundary has no face. A ray meets the fold where
//! M(x) = E + t d and det J(x) = 0; with t eliminated (the ray as two
//! planes) these are three equations in u, v, w, which Newton solves with
//! the exact gradient of det J (second derivatives of M, in the graph) from
//! the centre of each cell of a grid over the region.
//!
//! No trimming is needed: every M(x) of the parameter box is a point of
//! the image, so the nearest point a ray meets on the faces and the fold is
//! where it enters the image.

use crate::expr::interval::Interval;
use crate::expr::{Graph, NodeId, Param, Tape};
use crate::folds::ParamBox;
use crate::geom::{DVec3, Sphere};
use crate::solid::{Bounds, Range, Solid};

/// Samples per parameter of a fold cell for its sphere (widened like the
/// bounding spheres).
const CELL_SAMPLES: usize = 5;

/// The fold surface, with what its consumers need.
#[derive(Clone, Debug)]
pub struct Fold {
    /// The solid's graph with det J and its gradient added (the solid's own
    /// stays as the check made it: most solids do not fold).
    pub graph: Graph,
    /// M, ∂M/∂u, ∂M/∂v, ∂M/∂w, ∇ det J and det J: sixteen outputs.
    pub outputs: Vec<NodeId>,
    /// The outputs as a tape.
    pub tape: Tape,
    /// The region of the parameter box the fold analysis found the fold in.
    pub region: ParamBox,
    /// The Newton cells: the parts of a grid over the region where det J
    /// may vanish (by interval arithmetic), each with the sphere around its
    /// image.
    pub cells: Vec<FoldCell>,
}

/// One Newton cell of the fold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoldCell {
    /// Its part of the parameter box.
    pub params: ParamBox,
    /// Around M of its sampled points, widened like the bounding spheres.
    pub sphere: Sphere,
}

/// M, its Jacobian and det J with its gradient at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoldPoint {
    /// M.
    pub point: DVec3,
    /// ∂M/∂u, ∂M/∂v, ∂M/∂w.
    pub jacobian: [DVec3; 3],
    /// ∇ det J = (∂/∂u, ∂/∂v, ∂/∂w) det J.
    pub gradient: DVec3,
    /// det J.
    pub det: f64,
}

impl FoldPoint {
    /// The fold surface's normal (unnormalised): J's left null vector,
    /// which is the longest row of J's adjugate (J has rank 2 on the fold,
    /// and the adjugate's rows, the cross products of J's columns, are all
    /// parallel to it there; near the fold, nearly so). The first of equal
    /// lengths, as the shader's `fold_normal`.
    pub fn normal(&self) -> DVec3 {
        let [a, b, c] = self.jacobian;
        [b.cross(c), c.cross(a), a.cross(b)]
            .into_iter()
            .fold(DVec3::ZERO, |longest, x| {
                if x.length_squared() > longest.length_squared() {
                    x
                } else {
                    longest
                }
            })
    }

    /// The rows of the Newton system in u, v, w for a ray across which
    /// `across` are two unit directions, and its last right-hand side: the
    /// ray's two planes' rows Jᵀ e₁, Jᵀ e₂, and ∇ det J with det J, both
    /// scaled by (|Jᵀ e₁| + |Jᵀ e₂|) / |∇ det J| so that every row is a
    /// length (the step is the same; a singular test then does not depend
    /// on the solid's size). The right-hand side is (e₁ · (M − E),
    /// e₂ · (M − E), that det J).
    pub fn rows(&self, across: [DVec3; 2]) -> ([DVec3; 3], f64) {
        let [u, v, w] = self.jacobian;
        let row = |e: DVec3| DVec3::new(e.dot(u), e.dot(v), e.dot(w));
        let (r1, r2) = (row(across[0]), row(across[1]));
        let gradient = self.gradient.length();
        let scale = if gradient > 0.0 {
            (r1.length() + r2.length()) / gradient
        } else {
            0.0
        };
        ([r1, r2, self.gradient * scale], self.det * scale)
    }
}

impl Fold {
    /// The fold of `solid` in `region`, with cells over it: along each
    /// parameter the share of `along` (cells over its whole range) that the
    /// region spans, at least one.
    pub fn new(solid: &Solid, region: ParamBox, along: [u32; 3]) -> Fold {
        let mut graph = solid.graph().clone();
        let [u, v, w] = solid.jacobian();
        let det = {
            let cross = |g: &mut Graph, i: usize, k: usize| {
                let x = g.mul(v[i], w[k]);
                let y = g.mul(v[k], w[i]);
                g.sub(x, y)
            };
            let terms = [(0, 1, 2), (1, 2, 0), (2, 0, 1)].map(|(c, i, k)| {
                let minor = cross(&mut graph, i, k);
                graph.mul(u[c], minor)
            });
            let sum = graph.add(terms[0], terms[1]);
            graph.add(sum, terms[2])
        };
        let gradient = Param::ALL.map(|p| graph.derivative(det, p));
        let mut outputs = solid.point().to_vec();
        outputs.extend([u, v, w].iter().flatten());
        outputs.extend(gradient);
        outputs.push(det);
        let tape = Tape::new(&graph, &outputs);
        let ranges = solid.ranges();
        let counts: [u32; 3] = std::array::from_fn(|k| {
            let share = region.0[k].width() / ranges[k].width();
            ((along[k] as f64 * share).ceil() as u32).max(1)
        });
        let mut fold = Fold {
            graph,
            outputs,
            tape,
            region,
            cells: Vec::new(),
        };
        fold.cells = fold.grid(counts);
        fold
    }

    /// The cells of a `counts` grid over the region where det J may be 0.
    fn grid(&self, counts: [u32; 3]) -> Vec<FoldCell> {
        let (mut scratch, mut intervals) = (Vec::new(), vec![Interval::UNKNOWN; 16]);
        let point_tape = Tape::new(&self.graph, &self.outputs[0..3]);
        let total = counts.iter().product::<u32>();
        (0..total)
            .filter_map(|i| {
                let index = [
                    i % counts[0],
                    (i / counts[0]) % counts[1],
                    i / (counts[0] * counts[1]),
                ];
                let params = ParamBox(std::array::from_fn(|k| {
                    let r = self.region.0[k];
                    let step = r.width() / counts[k] as f64;
                    Range {
                        lo: r.lo + index[k] as f64 * step,
                        hi: r.lo + (index[k] + 1) as f64 * step,
                    }
                }));
                self.tape
                    .eval_intervals(params.intervals(), &mut scratch, &mut intervals);
                let det = intervals[15];
                if det.is_known() && !det.partial && (det.lo > 0.0 || det.hi < 0.0) {
                    return None;
                }
                let n = CELL_SAMPLES;
                let points = (0..n * n * n).map(|s| {
                    let at = [s % n, (s / n) % n, s / (n * n)];
                    params.at(at.map(|a| a as f64 / (n - 1) as f64))
                });
                let points = Bounds::sample(&point_tape, points);
                (!points.is_empty()).then(|| FoldCell {
                    params,
                    sphere: Bounds::of_points(&points).sphere(),
                })
            })
            .collect()
    }

    /// M, J, ∇ det J and det J at `at`.
    pub fn eval(&self, at: [f64; 3], scratch: &mut Vec<f64>) -> FoldPoint {
        let mut out = [0.0; 16];
        self.tape.eval_into(at, scratch, &mut out);
        let v = |k: usize| DVec3::from_slice(&out[3 * k..3 * k + 3]);
        FoldPoint {
            point: v(0),
            jacobian: [v(1), v(2), v(3)],
            gradient: v(4),
            det: out[15],
        }
    }
}
