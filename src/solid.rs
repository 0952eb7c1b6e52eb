//! A checked solid: the point M(u, v, w) as nodes of an expression graph,
//! its parameter ranges, and what every later stage reads of it, derived
//! once when the check makes it: the Jacobian, the six faces specialised in
//! the graph, the bounds, and (on first use) where det J changes sign.
//! What is derived from a solid by a later stage (its boundary plan) is
//! that stage's.
//!
//! A solid is immutable: every query takes `&self`.

use crate::expr::{Graph, NodeId, Param, Tape, Vec3};
use crate::folds::FoldAnalysis;
pub use crate::geom::Range;
use crate::geom::{DVec3, Sphere};
use crate::preimage::{overlap, Overlap, Preimages};
use std::sync::OnceLock;

/// A solid that passed the check.
#[derive(Clone, Debug)]
pub struct Solid {
    graph: Graph,
    point: Vec3,
    ranges: [Range; 3],
    jacobian: [Vec3; 3],
    faces: [Face; 6],
    bounds: Bounds,
    /// M at the finite points of a grid over the parameter box.
    samples: Vec<DVec3>,
    /// Where det J changes sign (built on first use).
    folds: OnceLock<FoldAnalysis>,
    /// Where the map covers part of its image twice (found on first use).
    overlap: OnceLock<Option<Overlap>>,
}

/// Which end of its range a face's fixed parameter sits at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum End {
    /// The start of the range, `lo`.
    Lo,
    /// The end of the range, `hi`.
    Hi,
}

/// One of the six faces of the parameter box: a parameter held at one end
/// of its range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FaceId {
    /// The parameter held fixed.
    pub fixed: Param,
    /// The end of its range it is held at.
    pub end: End,
}

impl FaceId {
    /// The paper's order: u=0, u=1, v=0, v=1, w=0, w=1.
    pub const ALL: [FaceId; 6] = [
        FaceId::new(Param::U, End::Lo),
        FaceId::new(Param::U, End::Hi),
        FaceId::new(Param::V, End::Lo),
        FaceId::new(Param::V, End::Hi),
        FaceId::new(Param::W, End::Lo),
        FaceId::new(Param::W, End::Hi),
    ];

    /// The face where `fixed` sits at `end`.
    pub const fn new(fixed: Param, end: End) -> FaceId {
        FaceId { fixed, end }
    }

    /// The face's place in [`FaceId::ALL`].
    pub fn index(self) -> usize {
        self.fixed as usize * 2 + (self.end == End::Hi) as usize
    }

    /// The two parameters that stay free on this face, in u, v, w order.
    pub fn free(self) -> [Param; 2] {
        match self.fixed {
            Param::U => [Param::V, Param::W],
            Param::V => [Param::U, Param::W],
            Param::W => [Param::U, Param::V],
        }
    }
}

/// A face specialised in the graph: M with the fixed parameter substituted
/// and folded, and its exact partial derivatives along the two free
/// parameters (a and b, in u, v, w order).
#[derive(Clone, Debug)]
pub struct Face {
    /// Which face of the parameter box this is.
    pub id: FaceId,
    /// The fixed parameter's value.
    pub value: f64,
    /// M on the face, a function of the two free parameters.
    pub point: Vec3,
    /// ∂M/∂a on the face.
    pub d_a: Vec3,
    /// ∂M/∂b on the face.
    pub d_b: Vec3,
}

impl Face {
    /// The nine outputs in order: point, ∂/∂a, ∂/∂b.
    pub fn outputs(&self) -> [NodeId; 9] {
        let [p, a, b] = [self.point, self.d_a, self.d_b];
        [p[0], p[1], p[2], a[0], a[1], a[2], b[0], b[1], b[2]]
    }
}

impl Solid {
    /// The solid M(u, v, w) = `point` over `ranges`, with its Jacobian and
    /// faces added to `graph` (in that order: the node order, and so the
    /// generated code, follows it).
    pub fn new(mut graph: Graph, point: Vec3, ranges: [Range; 3]) -> Solid {
        let jacobian = Param::ALL.map(|q| point.map(|c| graph.derivative(c, q)));
        let faces = FaceId::ALL.map(|id| {
            let value = match id.end {
                End::Lo => ranges[id.fixed as usize].lo,
                End::Hi => ranges[id.fixed as usize].hi,
            };
            let p = graph.substitute(&point, id.fixed, value);
            let face_point = [p[0], p[1], p[2]];
            let [a, b] = id.free();
            let d_a = face_point.map(|c| graph.derivative(c, a));
            let d_b = face_point.map(|c| graph.derivative(c, b));
            Face {
                id,
                value,
                point: face_point,
                d_a,
                d_b,
            }
        });
        let n = BOUNDS_SAMPLES;
        let samples = (0..n * n * n).map(|i| {
            let idx = [i % n, (i / n) % n, i / (n * n)];
            [0, 1, 2].map(|k| ranges[k].lerp(idx[k] as f64 / (n - 1) as f64))
        });
        let samples = Bounds::sample(&Tape::new(&graph, &point), samples);
        let bounds = Bounds::of_points(&samples);
        Solid {
            graph,
            point,
            ranges,
            jacobian,
            faces,
            bounds,
            samples,
            folds: OnceLock::new(),
            overlap: OnceLock::new(),
        }
    }

    /// The graph holding M, its derivatives and its faces.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// M(u, v, w).
    pub fn point(&self) -> Vec3 {
        self.point
    }

    /// The ranges of u, v, w.
    pub fn ranges(&self) -> [Range; 3] {
        self.ranges
    }

    /// The range of one parameter.
    pub fn range(&self, p: Param) -> Range {
        self.ranges[p as usize]
    }

    /// The Jacobian ∂M/∂(u, v, w) as columns.
    pub fn jacobian(&self) -> [Vec3; 3] {
        self.jacobian
    }

    /// M and its Jacobian's columns: the twelve outputs inside the solid.
    pub fn point_and_jacobian(&self) -> Vec<NodeId> {
        let mut outputs = self.point.to_vec();
        outputs.extend(self.jacobian.iter().flatten());
        outputs
    }

    /// The six faces in the paper's order.
    pub fn faces(&self) -> &[Face; 6] {
        &self.faces
    }

    /// One face.
    pub fn face(&self, id: FaceId) -> &Face {
        &self.faces[id.index()]
    }

    /// The value of a face's fixed parameter.
    pub fn face_value(&self, id: FaceId) -> f64 {
        self.face(id).value
    }

    /// `u=0`, `v=3.141592653589793`: the face named by its fixed parameter.
    pub fn face_name(&self, id: FaceId) -> String {
        format!("{}={}", id.fixed.name(), self.face_value(id))
    }

    /// A tape evaluating M.
    pub fn point_tape(&self) -> Tape {
        Tape::new(&self.graph, &self.point)
    }

    /// The bounding box and sphere of the solid, from M sampled on a grid
    /// over the parameter box (non-finite samples are skipped).
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    /// M at the finite points of a 17³ grid over the parameter box: what
    /// the bounds hold, and what a default view frames.
    pub fn samples(&self) -> &[DVec3] {
        &self.samples
    }

    /// Where the map folds (det J changes sign), analysed on first use.
    pub fn folds(&self) -> &FoldAnalysis {
        self.folds
            .get_or_init(|| FoldAnalysis::of(&self.graph, &self.jacobian, self.ranges))
    }

    /// A point the map reaches from two parameter points far apart, if
    /// one is found (`preimage::overlap`), looked for on first use.
    pub fn overlap(&self) -> Option<Overlap> {
        *self.overlap.get_or_init(|| {
            let tape = Tape::new(&self.graph, &self.point_and_jacobian());
            overlap(&Preimages::new(tape, self.ranges), &self.point_tape())
        })
    }

    /// Node counts for `tpps check --stats`: M alone, then M together with
    /// its three partial derivatives.
    pub fn stats(&self) -> SolidStats {
        SolidStats {
            m_nodes: self.graph.reachable(&self.point).len(),
            with_derivatives: self.graph.reachable(&self.point_and_jacobian()).len(),
            face_nodes: self
                .faces
                .iter()
                .map(|f| self.graph.reachable(&f.outputs()).len())
                .collect(),
        }
    }
}

/// The sizes `tpps check --stats` prints.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidStats {
    /// Nodes M needs.
    pub m_nodes: usize,
    /// Nodes M and its Jacobian need together.
    pub with_derivatives: usize,
    /// Per face, point and both partials together.
    pub face_nodes: Vec<usize>,
}

/// An axis-aligned box and the sphere around it, sampled from M.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The box's corner with the smallest x, y and z.
    pub min: DVec3,
    /// The box's corner with the largest x, y and z.
    pub max: DVec3,
    /// The centre of the box, and of the sphere.
    pub center: DVec3,
    /// The sphere's radius: half the box's diagonal, 5% larger for bulges
    /// between samples.
    pub radius: f64,
}

/// Samples per parameter for [`Solid::bounds`] (and the plan's samples of
/// a face).
pub(crate) const BOUNDS_SAMPLES: usize = 17;
/// Sampling misses bulges between samples: the sphere is this much larger.
pub(crate) const BOUNDS_MARGIN: f64 = 1.05;

impl Bounds {
    /// The finite values of a point tape at the samples.
    pub(crate) fn sample(tape: &Tape, samples: impl Iterator<Item = [f64; 3]>) -> Vec<DVec3> {
        let mut scratch = Vec::new();
        let mut out = [0.0; 3];
        samples
            .filter_map(|at| {
                tape.eval_into(at, &mut scratch, &mut out);
                Some(DVec3::from(out)).filter(|p| p.is_finite())
            })
            .collect()
    }

    /// The box and sphere around points; the unit sphere at the origin
    /// when there are none.
    pub(crate) fn of_points(points: &[DVec3]) -> Bounds {
        let Some(&first) = points.first() else {
            return Bounds {
                min: DVec3::NEG_ONE,
                max: DVec3::ONE,
                center: DVec3::ZERO,
                radius: 1.0,
            };
        };
        let (min, max) = points
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        let center = 0.5 * (min + max);
        Bounds {
            min,
            max,
            center,
            radius: ((max - center).length() * BOUNDS_MARGIN).max(1e-6),
        }
    }

    /// The bounding sphere.
    pub fn sphere(&self) -> Sphere {
        Sphere {
            center: self.center,
            radius: self.radius,
        }
    }
}
