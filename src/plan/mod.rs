//! Checked solid → its boundary plan: the surfaces a ray can meet, as a
//! list, each with everything its consumers need. The shader bakes the plan
//! into a constant table, the CPU renderer builds its tables from it, and
//! `mesh` and `intersect` read its surfaces; adding a kind of surface or a
//! solid adds entries, not code paths.
//!
//! The surfaces are the six faces of the parameter box, in the paper's
//! order, each analysed once here (its kind, Newton cells, plane, corners and
//! enclosure tree) from its exact derivatives and samples over it; and, where the
//! map folds, the fold surface det J = 0 (`fold`).

mod cell_box;
pub mod enclosure;
pub mod fold;
mod polygon;
pub mod proxy;

pub use cell_box::CellBox;
pub use enclosure::EnclosureTree;
pub use polygon::Polygon;

use crate::expr::{Graph, Param, Tape, Vec3};
use crate::geom::{unit, DVec3, Plane, Sphere};
use crate::solid::{Bounds, Face, FaceId, Range, Solid, BOUNDS_SAMPLES};

/// Turning, in degrees, of the normal or a parameter line per Newton cell
/// of a curved or flat face. Newton converges from a cell's centre over 45°
/// on every example (no wrong pixel in the accuracy bench); fewer cells are
/// fewer evaluations a pixel (with 20° cells the curved examples took up
/// to 2.8× as long on lavapipe).
pub const CELL_TURN: f64 = 45.0;
/// Newton cells per parameter of a face, at most.
pub const MAX_CELLS: u32 = 16;
/// Newton cells per parameter inside the solid, at most (their cube is the
/// work of one point in the worst case).
pub const MAX_INTERIOR_CELLS: u32 = 8;

/// How a surface is intersected, decided from its symbolic derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaceKind {
    /// A convex polygon in one plane: affine in both free parameters (a
    /// parallelogram), or a bilinear patch whose corners are coplanar and
    /// convex (a triangle where an edge collapses). The ray meets the plane
    /// in one division; the point is on the face when it is inside every
    /// edge.
    Plane = 0,
    /// ∂M/∂a free of a and ∂M/∂b free of b, not a convex polygon: a
    /// bilinear patch; closed form (a quadratic).
    Bilinear = 1,
    /// Anything else: Newton with the exact Jacobian from a grid of starts.
    Curved = 2,
    /// One side of a seam: the faces p=lo and p=hi are the same point set
    /// (a full turn of an angle), inside the solid, so neither is boundary
    /// and neither is intersected.
    Seam = 3,
    /// No area: the face collapses to a curve or a point (an edge, an apex,
    /// an axis), so no ray can hit it.
    Degenerate = 4,
    /// In one plane but not affine in its parameters (a disc or an annulus
    /// in polar coordinates): the ray meets the plane in one division, and
    /// Newton only finds the parameters of that point.
    Flat = 5,
}

impl FaceKind {
    /// Every kind, in the order of their numbers (the shader's `KIND_*`).
    pub const ALL: [FaceKind; 6] = [
        FaceKind::Plane,
        FaceKind::Bilinear,
        FaceKind::Curved,
        FaceKind::Seam,
        FaceKind::Degenerate,
        FaceKind::Flat,
    ];

    /// How `tpps compile` reports the kind.
    pub fn name(self) -> &'static str {
        match self {
            FaceKind::Plane => "plane",
            FaceKind::Bilinear => "bilinear",
            FaceKind::Curved => "curved",
            FaceKind::Seam => "seam (skipped)",
            FaceKind::Degenerate => "no area (skipped)",
            FaceKind::Flat => "flat",
        }
    }

    /// The name of the shader constant for this kind (`KIND_PLANE`, …).
    pub fn constant_name(self) -> &'static str {
        match self {
            FaceKind::Plane => "KIND_PLANE",
            FaceKind::Bilinear => "KIND_BILINEAR",
            FaceKind::Curved => "KIND_CURVED",
            FaceKind::Seam => "KIND_SEAM",
            FaceKind::Degenerate => "KIND_DEGENERATE",
            FaceKind::Flat => "KIND_FLAT",
        }
    }

    /// Whether a ray can meet a surface of this kind (seams and faces
    /// without area are not boundary).
    pub fn is_boundary(self) -> bool {
        !matches!(self, FaceKind::Seam | FaceKind::Degenerate)
    }

    /// Whether the kind has a closed form (no Newton search).
    pub fn is_closed_form(self) -> bool {
        matches!(self, FaceKind::Plane | FaceKind::Bilinear)
    }
}

/// How a surface's parameters map to u, v, w: the fixed parameter's value,
/// and the two free parameters (a and b) with their ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceMap {
    /// The parameter held fixed on the surface.
    pub fixed: Param,
    /// The value it is held at.
    pub value: f64,
    /// The free parameters a and b, in u, v, w order.
    pub free: [Param; 2],
    /// The ranges of a and b.
    pub ranges: [Range; 2],
}

impl FaceMap {
    /// The map of a face of a solid whose parameters span `ranges`.
    pub fn new(id: FaceId, value: f64, ranges: [Range; 3]) -> FaceMap {
        let free = id.free();
        FaceMap {
            fixed: id.fixed,
            value,
            free,
            ranges: free.map(|p| ranges[p as usize]),
        }
    }

    /// u, v, w at free parameters (a, b).
    pub fn params(&self, a: f64, b: f64) -> [f64; 3] {
        let mut at = [0.0; 3];
        at[self.fixed as usize] = self.value;
        at[self.free[0] as usize] = a;
        at[self.free[1] as usize] = b;
        at
    }

    /// u, v, w at the fractions (s, r) of the free parameters' ranges.
    pub fn at(&self, s: f64, r: f64) -> [f64; 3] {
        self.params(self.ranges[0].lerp(s), self.ranges[1].lerp(r))
    }

    /// u, v, w on an n × n grid over the face, row by row along a.
    pub fn grid(&self, n: usize) -> impl Iterator<Item = [f64; 3]> + '_ {
        let step = 1.0 / (n - 1) as f64;
        (0..n * n).map(move |i| self.at((i % n) as f64 * step, (i / n) as f64 * step))
    }
}

/// M and its partials along a surface's free parameters at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// M at the point.
    pub point: DVec3,
    /// ∂M/∂a there.
    pub d_a: DVec3,
    /// ∂M/∂b there.
    pub d_b: DVec3,
}

/// One surface of the boundary.
#[derive(Clone, Debug)]
pub struct Surface {
    /// The face of the parameter box it is.
    pub face: FaceId,
    /// How a ray is intersected with it.
    pub kind: FaceKind,
    /// How its parameters a and b map to u, v, w.
    pub map: FaceMap,
    /// Around every sampled point of the surface.
    pub sphere: Sphere,
    /// Newton cells along a and b.
    pub cells: [u32; 2],
    /// The plane of a flat or polygon face.
    pub plane: Option<Plane>,
    /// M at the corners of the parameter box, in winding order: (lo, lo),
    /// (hi, lo), (hi, hi), (lo, hi); all a bilinear patch needs.
    pub corners: [DVec3; 4],
    /// M, ∂M/∂a and ∂M/∂b: nine outputs.
    pub tape: Tape,
    /// M alone.
    pub point_tape: Tape,
    /// Interval bounds over a tree of boxes of its rectangle, for the
    /// certified search (empty where no ray can meet it: seams, faces
    /// without area).
    pub tree: EnclosureTree,
}

impl Surface {
    /// M and its partials at (a, b).
    pub fn eval(&self, a: f64, b: f64, scratch: &mut Vec<f64>) -> SurfacePoint {
        let mut out = [0.0; 9];
        self.tape
            .eval_into(self.map.params(a, b), scratch, &mut out);
        SurfacePoint {
            point: DVec3::from_slice(&out[0..3]),
            d_a: DVec3::from_slice(&out[3..6]),
            d_b: DVec3::from_slice(&out[6..9]),
        }
    }

    /// M at (a, b).
    pub fn point(&self, a: f64, b: f64, scratch: &mut Vec<f64>) -> DVec3 {
        let mut out = [0.0; 3];
        self.point_tape
            .eval_into(self.map.params(a, b), scratch, &mut out);
        DVec3::from(out)
    }
}

/// The boundary of a solid as data.
#[derive(Clone, Debug)]
pub struct BoundaryPlan {
    /// The six faces in the paper's order, seams and faces without area
    /// among them (their kind says so).
    pub surfaces: Vec<Surface>,
    /// Where the map folds, the fold surface: boundary with no face.
    pub fold: Option<fold::Fold>,
    /// Newton cells along u, v, w for finding the parameters of a point
    /// inside the solid (sections): along each parameter as many as the
    /// faces with it free have, at most `MAX_INTERIOR_CELLS`.
    pub interior_cells: [u32; 3],
}

impl BoundaryPlan {
    /// Plans the boundary of `solid`, each face with its own Newton cells.
    /// Sampling the faces takes a while: whatever holds a solid for long
    /// (a [`crate::Compiled`]) plans it once and keeps the plan.
    pub fn of(solid: &Solid) -> BoundaryPlan {
        BoundaryPlan::new(solid, None)
    }

    /// Plans the boundary of `solid`, each face with its own Newton cells,
    /// or `cells` × `cells` on every face (the dense reference search).
    pub fn new(solid: &Solid, cells: Option<u32>) -> BoundaryPlan {
        let graph = solid.graph();
        let radius = solid.bounds().radius;
        let analyses: Vec<Analysis> = solid
            .faces()
            .iter()
            .map(|face| Analysis::new(graph, face, solid.ranges()))
            .collect();
        let mut kinds: Vec<FaceKind> = analyses.iter().map(|a| a.kind(radius)).collect();
        let jacobian = Tape::new(graph, &solid.jacobian().concat());
        for p in Param::ALL {
            let (lo, hi) = (2 * p as usize, 2 * p as usize + 1);
            if analyses[lo].same_points(&analyses[hi], radius)
                && opposite_sides(&analyses[lo], &analyses[hi], &jacobian)
            {
                kinds[lo] = FaceKind::Seam;
                kinds[hi] = FaceKind::Seam;
            }
        }
        let natural: Vec<[u32; 2]> = analyses.iter().map(Analysis::cells).collect();
        let mut interior_cells = [2u32; 3];
        for (analysis, along) in analyses.iter().zip(&natural) {
            for (p, n) in analysis.map.free.into_iter().zip(along) {
                interior_cells[p as usize] = interior_cells[p as usize].max(*n);
            }
        }
        let interior_cells = interior_cells.map(|n| n.min(MAX_INTERIOR_CELLS));
        let fold = solid
            .folds()
            .fold
            .map(|region| fold::Fold::new(solid, region, cells.map_or(interior_cells, |n| [n; 3])));
        let surfaces = analyses
            .into_iter()
            .zip(kinds)
            .zip(natural)
            .map(|((analysis, kind), natural)| {
                let grid = cells.map_or(natural, |n| [n, n]);
                analysis.surface(kind, grid)
            })
            .collect();
        BoundaryPlan {
            surfaces,
            fold,
            interior_cells,
        }
    }

    /// Each surface's kind, in order.
    pub fn kinds(&self) -> Vec<FaceKind> {
        self.surfaces.iter().map(|s| s.kind).collect()
    }

    /// The surfaces a ray can meet.
    pub fn boundary(&self) -> impl Iterator<Item = &Surface> {
        self.surfaces.iter().filter(|s| s.kind.is_boundary())
    }
}

/// Whether the solid lies on both sides of two faces that are one point set
/// (`lo` at the start of the fixed parameter's range, `hi` at its end): a
/// seam, as where an angle turns full circle, and not boundary. A solid
/// folded back onto its own face lies on one side of both: they are
/// boundary. The solid goes in along ∂M/∂p from `lo`, along −∂M/∂p from
/// `hi`; the samples' majority decides.
fn opposite_sides(lo: &Analysis, hi: &Analysis, jacobian: &Tape) -> bool {
    let p = lo.map.fixed as usize;
    let (mut scratch, mut j) = (Vec::new(), [0.0; 9]);
    let mut inward = |at: [f64; 3]| {
        jacobian.eval_into(at, &mut scratch, &mut j);
        DVec3::from_slice(&j[3 * p..3 * p + 3])
    };
    let (mut opposite, mut same) = (0, 0);
    let n = BOUNDS_SAMPLES;
    for (k, frame) in lo.frames.iter().enumerate() {
        let Some(normal) = frame.normal else { continue };
        // The sample of `frames` (a-major), on both faces.
        let (s, r) = (
            (k / n) as f64 / (n - 1) as f64,
            (k % n) as f64 / (n - 1) as f64,
        );
        let (x, y) = (lo.map.at(s, r), hi.map.at(s, r));
        let (from_lo, from_hi) = (normal.dot(inward(x)), -normal.dot(inward(y)));
        if from_lo * from_hi < 0.0 {
            opposite += 1;
        } else if from_lo * from_hi > 0.0 {
            same += 1;
        }
    }
    opposite >= same
}

/// A face being planned: its map and tapes, made once.
struct Analysis<'a> {
    graph: &'a Graph,
    face: &'a Face,
    map: FaceMap,
    point_tape: Tape,
    /// ∂M/∂a and ∂M/∂b.
    partials: Tape,
    /// ∂M/∂a, ∂M/∂b and their cross product on an n × n grid over the
    /// face, n = BOUNDS_SAMPLES: frames[i * n + j] at the i-th a and the
    /// j-th b sample (the kind, the cells and the plane all read them).
    frames: Vec<Frame>,
}

/// A face's partials at a sample and their cross product (None where not
/// finite).
#[derive(Clone, Copy)]
struct Frame {
    normal: Option<DVec3>,
    tangents: [Option<DVec3>; 2],
}

impl<'a> Analysis<'a> {
    fn new(graph: &'a Graph, face: &'a Face, ranges: [Range; 3]) -> Analysis<'a> {
        let mut partials = face.d_a.to_vec();
        partials.extend(face.d_b);
        let map = FaceMap::new(face.id, face.value, ranges);
        let partials = Tape::new(graph, &partials);
        Analysis {
            graph,
            face,
            frames: frames(&map, &partials),
            map,
            point_tape: Tape::new(graph, &face.point),
            partials,
        }
    }

    fn surface(self, kind: FaceKind, cells: [u32; 2]) -> Surface {
        let plane = match kind {
            FaceKind::Flat => self.plane(),
            _ => None,
        };
        let mut surface = Surface {
            face: self.face.id,
            kind,
            map: self.map,
            sphere: self.sphere(),
            cells,
            plane,
            corners: self.corners(),
            tape: Tape::new(self.graph, &self.face.outputs()),
            point_tape: self.point_tape,
            tree: EnclosureTree::default(),
        };
        if kind.is_boundary() {
            surface.tree = EnclosureTree::of(&surface);
        }
        surface
    }

    fn point(&self, at: [f64; 3]) -> DVec3 {
        DVec3::from_slice(&self.point_tape.eval(at))
    }

    /// Plane, bilinear patch or curved, from which partials depend on what;
    /// a face without area is degenerate, a bilinear one that is a convex
    /// polygon a plane, a curved one in one plane flat.
    fn kind(&self, radius: f64) -> FaceKind {
        let [a, b] = self.map.free;
        let depends = |v: &Vec3, p: Param| v.iter().any(|&c| self.graph.depends_on(c, p));
        let (da_a, da_b) = (depends(&self.face.d_a, a), depends(&self.face.d_a, b));
        let (db_a, db_b) = (depends(&self.face.d_b, a), depends(&self.face.d_b, b));
        let no_area = self
            .frames
            .iter()
            .filter_map(|f| f.normal)
            .all(|n| n.length() <= 1e-9 * radius.powi(2));
        if no_area {
            FaceKind::Degenerate
        } else if !(da_a || da_b || db_a || db_b) {
            FaceKind::Plane
        } else if !da_a && !db_b {
            match self.is_convex_polygon(1e-9 * radius) {
                true => FaceKind::Plane,
                false => FaceKind::Bilinear,
            }
        } else if self.plane().is_some() {
            FaceKind::Flat
        } else {
            FaceKind::Curved
        }
    }

    /// M at the corners of the face's parameter box, in winding order.
    fn corners(&self) -> [DVec3; 4] {
        [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(s, r)| self.point(self.map.at(s, r)))
    }

    /// Whether a face bilinear in its parameters is a convex polygon: its
    /// corners in one plane (within `tolerance`), each turn between
    /// consecutive edges (collapsed ones left out) the same way.
    fn is_convex_polygon(&self, tolerance: f64) -> bool {
        let q = self.corners();
        let Some(normal) = (q[2] - q[0]).cross(q[3] - q[1]).try_normalize() else {
            return false;
        };
        if q.iter().any(|p| normal.dot(*p - q[0]).abs() > tolerance) {
            return false;
        }
        let edges: Vec<DVec3> = (0..4)
            .map(|i| q[(i + 1) % 4] - q[i])
            .filter(|e| e.length() > tolerance)
            .collect();
        (0..edges.len()).all(|i| {
            let (e, f) = (edges[i], edges[(i + 1) % edges.len()]);
            e.cross(f).dot(normal) >= -tolerance * e.length().max(f.length())
        })
    }

    /// Whether this face and `other` (the other end of the same parameter)
    /// give the same point at every sample of their shared free parameters.
    fn same_points(&self, other: &Analysis, radius: f64) -> bool {
        let tolerance = 1e-9 * (1.0 + radius);
        let n = BOUNDS_SAMPLES;
        self.map.grid(n).zip(other.map.grid(n)).all(|(x, y)| {
            // Not max_element: it passes over NaN, and a face that is
            // not defined is not the same as one that is.
            let gap = (self.point(x) - other.point(y)).abs();
            gap.cmple(DVec3::splat(tolerance)).all()
        })
    }

    /// Newton cells along a and b for a curved or flat face: one per
    /// `CELL_TURN` of the turning of the normal or of the parameter line
    /// along that parameter (the most over the rows of a sample grid), at
    /// least 1 and at most `MAX_CELLS`. Within a cell the face is close to
    /// affine, so Newton kept inside it finds the cell's root; along a
    /// straight direction it is exact, and one cell is fewest evaluations.
    /// (A disc in polar coordinates has a constant normal but circles for
    /// lines.)
    fn cells(&self) -> [u32; 2] {
        let n = BOUNDS_SAMPLES;
        let all = &self.frames;
        let frame = |i: usize, j: usize| &all[i * n + j];
        let angle = |x: Option<DVec3>, y: Option<DVec3>| match (x.and_then(unit), y.and_then(unit))
        {
            (Some(x), Some(y)) => x.dot(y).clamp(-1.0, 1.0).acos(),
            _ => 0.0,
        };
        // How much the normal and the line along parameter `k` turn between
        // two neighbouring samples.
        let turning = |x: &Frame, y: &Frame, k: usize| {
            angle(x.normal, y.normal).max(angle(x.tangents[k], y.tangents[k]))
        };
        let mut turn = [0.0f64; 2];
        for j in 0..n {
            let along_a: f64 = (1..n)
                .map(|i| turning(frame(i - 1, j), frame(i, j), 0))
                .sum();
            let along_b: f64 = (1..n)
                .map(|i| turning(frame(j, i - 1), frame(j, i), 1))
                .sum();
            turn[0] = turn[0].max(along_a);
            turn[1] = turn[1].max(along_b);
        }
        // Where the face is defined on part of a line only (sqrt(u) over
        // u in [-1, 1]), a cell's centre may be where it is not, or where
        // its derivative is infinite: no start for Newton. The most cells
        // along that parameter put centres inside the defined part.
        let partial = |defined: &mut dyn Iterator<Item = bool>| {
            let defined: Vec<bool> = defined.collect();
            defined.windows(2).any(|w| w[0] != w[1])
        };
        let partial_a = (0..n).any(|j| partial(&mut (0..n).map(|i| frame(i, j).normal.is_some())));
        let partial_b = (0..n).any(|i| partial(&mut (0..n).map(|j| frame(i, j).normal.is_some())));
        // A full turn is 8 cells, not 9 from rounding in the angles' sum.
        let cells =
            turn.map(|t| ((t / CELL_TURN.to_radians() - 1e-6).ceil() as u32).clamp(1, MAX_CELLS));
        let mut cells = [
            if partial_a { MAX_CELLS } else { cells[0] },
            if partial_b { MAX_CELLS } else { cells[1] },
        ];
        // Where a partial vanishes at a cell's centre (x³ at 0), Newton has
        // no start there: twice as many cells along it, until no centre
        // sits on such a point.
        while let Some(k) = self.stalled(cells).filter(|&k| cells[k] < MAX_CELLS) {
            cells[k] = (2 * cells[k]).min(MAX_CELLS);
        }
        cells
    }

    /// The free parameter along which a partial vanishes (is below 1e-9 of
    /// its largest sampled length) at the centre of some cell of a
    /// `cells` grid, if any.
    fn stalled(&self, cells: [u32; 2]) -> Option<usize> {
        let longest = [0, 1].map(|k| {
            self.frames
                .iter()
                .filter_map(|f| f.tangents[k])
                .map(DVec3::length)
                .fold(0.0, f64::max)
        });
        let (mut scratch, mut d) = (Vec::new(), [0.0; 6]);
        for j in 0..cells[1] {
            for i in 0..cells[0] {
                let s = (i as f64 + 0.5) / cells[0] as f64;
                let r = (j as f64 + 0.5) / cells[1] as f64;
                self.partials
                    .eval_into(self.map.at(s, r), &mut scratch, &mut d);
                let lengths = [0, 3].map(|o| DVec3::from_slice(&d[o..o + 3]).length());
                // (A face with no extent along a parameter has no area:
                // never searched, nothing to split.)
                if let Some(k) =
                    (0..2).find(|&k| longest[k] > 0.0 && lengths[k] <= 1e-9 * longest[k])
                {
                    return Some(k);
                }
            }
        }
        None
    }

    /// The sphere around the face, sampled on a grid over its parameters and
    /// widened like the solid's: a ray that misses it cannot hit the face.
    fn sphere(&self) -> Sphere {
        Bounds::of_points(&Bounds::sample(
            &self.point_tape,
            self.map.grid(BOUNDS_SAMPLES),
        ))
        .sphere()
    }

    /// The plane the face lies in, if it lies in one: every sampled normal
    /// parallel to the largest and every sampled point on it.
    fn plane(&self) -> Option<Plane> {
        let normals: Vec<DVec3> = self.frames.iter().filter_map(|f| f.normal).collect();
        let largest = normals
            .iter()
            .max_by(|a, b| a.length().total_cmp(&b.length()))?;
        let n = unit(*largest)?;
        let parallel = normals.iter().all(|m| {
            let len = m.length();
            len <= 1e-12 || m.dot(n).abs() >= (1.0 - 1e-9) * len
        });
        if !parallel {
            return None;
        }
        let points: Vec<DVec3> = self
            .map
            .grid(BOUNDS_SAMPLES)
            .map(|at| self.point(at))
            .filter(|p| p.is_finite())
            .collect();
        let d = n.dot(*points.first()?);
        let size = points
            .iter()
            .map(|p| (n.dot(*p) - d).abs())
            .fold(0.0, f64::max);
        let scale = 1.0
            + points
                .iter()
                .map(|p| p.abs().max_element())
                .fold(0.0, f64::max);
        (size <= 1e-9 * scale).then_some(Plane {
            normal: n,
            offset: d,
        })
    }
}

/// ∂M/∂a, ∂M/∂b (the tape `partials`) and their cross product on the
/// grid of [`Analysis::frames`].
fn frames(map: &FaceMap, partials: &Tape) -> Vec<Frame> {
    let n = BOUNDS_SAMPLES;
    let finite = |c: DVec3| c.is_finite().then_some(c);
    (0..n * n)
        .map(|k| {
            let (i, j) = (k / n, k % n);
            let at = map.at(i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64);
            let d = partials.eval(at);
            let (d_a, d_b) = (DVec3::from_slice(&d[0..3]), DVec3::from_slice(&d[3..6]));
            Frame {
                normal: finite(d_a.cross(d_b)),
                tangents: [finite(d_a), finite(d_b)],
            }
        })
        .collect()
}
