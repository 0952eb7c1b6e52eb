//! A checked solid: the point M(u, v, w) as nodes of an expression graph, the
//! parameter ranges, and its six boundary faces.

use crate::expr::{Graph, NodeId, Param, Tape, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
}

impl Range {
    pub const UNIT: Range = Range { lo: 0.0, hi: 1.0 };

    pub fn width(self) -> f64 {
        self.hi - self.lo
    }

    /// The point `s` of the way from `lo` to `hi`.
    pub fn lerp(self, s: f64) -> f64 {
        self.lo + s * self.width()
    }
}

#[derive(Clone, Debug)]
pub struct Solid {
    pub graph: Graph,
    /// M(u, v, w).
    pub point: Vec3,
    /// The ranges of u, v, w.
    pub ranges: [Range; 3],
}

/// Which end of its range a face's fixed parameter sits at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum End {
    Lo,
    Hi,
}

/// One of the six boundary faces: a parameter held at one end of its range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FaceId {
    pub fixed: Param,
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

    pub const fn new(fixed: Param, end: End) -> FaceId {
        FaceId { fixed, end }
    }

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

/// How a face is intersected, decided from its symbolic derivatives.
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
}

/// A boundary face specialised in the graph: M with the fixed parameter
/// substituted and folded, and its exact partial derivatives along the two
/// free parameters.
#[derive(Clone, Debug)]
pub struct Face {
    pub id: FaceId,
    /// The fixed parameter's value.
    pub value: f64,
    pub point: Vec3,
    pub d_a: Vec3,
    pub d_b: Vec3,
}

impl Face {
    /// M at the corners of the face's parameter box, in winding order: (lo,
    /// lo), (hi, lo), (hi, hi), (lo, hi).
    pub fn corners(&self, graph: &Graph, ranges: &[Range; 3]) -> [[f64; 3]; 4] {
        let tape = Tape::new(graph, &self.point);
        let [pa, pb] = self.id.free();
        let [ra, rb] = [pa, pb].map(|p| ranges[p as usize]);
        [
            (ra.lo, rb.lo),
            (ra.hi, rb.lo),
            (ra.hi, rb.hi),
            (ra.lo, rb.hi),
        ]
        .map(|(a, b)| {
            let mut at = [0.0; 3];
            at[self.id.fixed as usize] = self.value;
            at[pa as usize] = a;
            at[pb as usize] = b;
            let p = tape.eval(at);
            [p[0], p[1], p[2]]
        })
    }

    /// Whether a face bilinear in its parameters is a convex polygon: its
    /// corners in one plane (within `tolerance`), each turn between
    /// consecutive edges (collapsed ones left out) the same way.
    pub fn is_convex_polygon(&self, graph: &Graph, ranges: &[Range; 3], tolerance: f64) -> bool {
        use crate::intersect::{cross, dot, norm, sub};
        let q = self.corners(graph, ranges);
        let n = cross(sub(q[2], q[0]), sub(q[3], q[1]));
        let Some(unit) = (norm(n) > 0.0).then(|| n.map(|c| c / norm(n))) else {
            return false;
        };
        if q.iter().any(|p| dot(unit, sub(*p, q[0])).abs() > tolerance) {
            return false;
        }
        let edges: Vec<[f64; 3]> = (0..4)
            .map(|i| sub(q[(i + 1) % 4], q[i]))
            .filter(|e| norm(*e) > tolerance)
            .collect();
        (0..edges.len()).all(|i| {
            let (e, f) = (edges[i], edges[(i + 1) % edges.len()]);
            dot(cross(e, f), unit) >= -tolerance * norm(e).max(norm(f))
        })
    }

    /// Plane, bilinear patch or curved, from which partials depend on what
    /// (a bilinear patch may still be a convex polygon: `Solid::face_kinds`).
    pub fn kind(&self, graph: &Graph) -> FaceKind {
        let [a, b] = self.id.free();
        let depends = |v: &Vec3, p: Param| v.iter().any(|&c| graph.depends_on(c, p));
        let (da_a, da_b) = (depends(&self.d_a, a), depends(&self.d_a, b));
        let (db_a, db_b) = (depends(&self.d_b, a), depends(&self.d_b, b));
        if !(da_a || da_b || db_a || db_b) {
            FaceKind::Plane
        } else if !da_a && !db_b {
            FaceKind::Bilinear
        } else {
            FaceKind::Curved
        }
    }

    /// Newton cells along a and b for a curved or flat face: one per
    /// `CELL_TURN` of the turning of the normal or of the parameter line
    /// along that parameter (the most over the rows of a sample grid), at
    /// least 1 and at most `MAX_CELLS`. Within a cell the face is close to
    /// affine, so Newton kept inside it finds the cell's root; along a
    /// straight direction it is exact, and one cell is fewest evaluations.
    /// (A disc in polar coordinates has a constant normal but circles for
    /// lines.)
    pub fn cells(&self, graph: &Graph, ranges: &[Range; 3]) -> [u32; 2] {
        let n = BOUNDS_SAMPLES;
        // frames[i][j] is at the i-th a and the j-th b sample.
        let frames: Vec<Vec<Frame>> = self
            .frames(graph, ranges)
            .chunks(n)
            .map(<[Frame]>::to_vec)
            .collect();
        let angle = |x: Option<[f64; 3]>, y: Option<[f64; 3]>| match (unit(x), unit(y)) {
            (Some(x), Some(y)) => (x[0] * y[0] + x[1] * y[1] + x[2] * y[2])
                .clamp(-1.0, 1.0)
                .acos(),
            _ => 0.0,
        };
        // How much the normal and the line along parameter `k` turn between
        // two neighbouring samples.
        let turning = |x: &Frame, y: &Frame, k: usize| {
            angle(x.normal, y.normal).max(angle(x.tangents[k], y.tangents[k]))
        };
        let mut turn = [0.0f64; 2];
        for (j, row) in frames.iter().enumerate() {
            let along_a: f64 = (1..n)
                .map(|i| turning(&frames[i - 1][j], &frames[i][j], 0))
                .sum();
            let along_b: f64 = row.windows(2).map(|w| turning(&w[0], &w[1], 1)).sum();
            turn[0] = turn[0].max(along_a);
            turn[1] = turn[1].max(along_b);
        }
        // Where the face is defined on part of a line only (sqrt(u) over
        // u in [-1, 1]), a cell's centre may be where it is not, or where
        // its derivative is infinite: no start for Newton. The most cells
        // along that parameter put centres inside the defined part.
        let partial = |frames: &mut dyn Iterator<Item = &Frame>| {
            let defined: Vec<bool> = frames.map(|f| f.normal.is_some()).collect();
            defined.windows(2).any(|w| w[0] != w[1])
        };
        let partial_a = (0..n).any(|j| partial(&mut (0..n).map(|i| &frames[i][j])));
        let partial_b = frames.iter().any(|row| partial(&mut row.iter()));
        // A full turn is 8 cells, not 9 from rounding in the angles' sum.
        let cells =
            turn.map(|t| ((t / CELL_TURN.to_radians() - 1e-6).ceil() as u32).clamp(1, MAX_CELLS));
        [
            if partial_a { MAX_CELLS } else { cells[0] },
            if partial_b { MAX_CELLS } else { cells[1] },
        ]
    }

    /// ∂M/∂a × ∂M/∂b on the grid of `frames`.
    fn normals(&self, graph: &Graph, ranges: &[Range; 3]) -> Vec<Option<[f64; 3]>> {
        self.frames(graph, ranges)
            .into_iter()
            .map(|f| f.normal)
            .collect()
    }

    /// ∂M/∂a, ∂M/∂b and their cross product on a grid over the face, row by
    /// row along a (None where not finite).
    fn frames(&self, graph: &Graph, ranges: &[Range; 3]) -> Vec<Frame> {
        let n = BOUNDS_SAMPLES;
        let [pa, pb] = self.id.free();
        let mut outputs = self.d_a.to_vec();
        outputs.extend(self.d_b);
        let tape = Tape::new(graph, &outputs);
        let finite = |c: [f64; 3]| c.iter().all(|x| x.is_finite()).then_some(c);
        (0..n * n)
            .map(|k| {
                let (i, j) = (k / n, k % n);
                let mut at = [0.0; 3];
                at[self.id.fixed as usize] = self.value;
                at[pa as usize] = ranges[pa as usize].lerp(i as f64 / (n - 1) as f64);
                at[pb as usize] = ranges[pb as usize].lerp(j as f64 / (n - 1) as f64);
                let d = tape.eval(at);
                let (d_a, d_b) = ([d[0], d[1], d[2]], [d[3], d[4], d[5]]);
                Frame {
                    normal: finite([
                        d_a[1] * d_b[2] - d_a[2] * d_b[1],
                        d_a[2] * d_b[0] - d_a[0] * d_b[2],
                        d_a[0] * d_b[1] - d_a[1] * d_b[0],
                    ]),
                    tangents: [finite(d_a), finite(d_b)],
                }
            })
            .collect()
    }

    /// The sphere around the face, sampled on a grid over its parameters and
    /// widened like the solid's: a ray that misses it cannot hit the face.
    pub fn bounds(&self, graph: &Graph, ranges: &[Range; 3]) -> Bounds {
        let tape = Tape::new(graph, &self.point);
        let [pa, pb] = self.id.free();
        let n = BOUNDS_SAMPLES;
        let samples = (0..n * n).map(|i| {
            let mut at = [0.0; 3];
            at[self.id.fixed as usize] = self.value;
            at[pa as usize] = ranges[pa as usize].lerp((i % n) as f64 / (n - 1) as f64);
            at[pb as usize] = ranges[pb as usize].lerp((i / n) as f64 / (n - 1) as f64);
            at
        });
        Bounds::of_samples(&tape, samples)
    }

    /// How far a point of a block of `group`×`group` Newton cells (fewer at
    /// the far edges) lies from the block's centre at most, over the face's
    /// blocks: the largest of `reaches`. A ray farther than this from a
    /// block's centre cannot meet the block. `group` 1 gives the cells' own
    /// reach.
    pub fn reach(&self, graph: &Graph, ranges: &[Range; 3], cells: [u32; 2], group: u32) -> f64 {
        self.reaches(graph, ranges, cells, group)
            .into_iter()
            .fold(0.0, f64::max)
    }

    /// How far a point of each block of `group`×`group` cells lies from the
    /// block's centre at most (blocks row by row along a): sampled on a
    /// grid over the block and widened like the bounding spheres.
    pub fn reaches(
        &self,
        graph: &Graph,
        ranges: &[Range; 3],
        cells: [u32; 2],
        group: u32,
    ) -> Vec<f64> {
        let tape = Tape::new(graph, &self.point);
        let [pa, pb] = self.id.free();
        let n = (CELL_SAMPLES - 1) * group as usize + 1;
        let [na, nb] = cells;
        let blocks = cells.map(|c| c.div_ceil(group));
        let (mut scratch, mut centre, mut point) = (Vec::new(), [0.0; 3], [0.0; 3]);
        let mut reaches = Vec::new();
        for s in 0..blocks[0] * blocks[1] {
            let mut reach = 0.0f64;
            let first = [s % blocks[0], s / blocks[0]].map(|b| (b * group) as f64);
            let last = [
                (first[0] as u32 + group).min(na) as f64,
                (first[1] as u32 + group).min(nb) as f64,
            ];
            let at = |x: f64, y: f64| {
                let mut at = [0.0; 3];
                at[self.id.fixed as usize] = self.value;
                at[pa as usize] =
                    ranges[pa as usize].lerp((first[0] + x * (last[0] - first[0])) / na as f64);
                at[pb as usize] =
                    ranges[pb as usize].lerp((first[1] + y * (last[1] - first[1])) / nb as f64);
                at
            };
            tape.eval_into(at(0.5, 0.5), &mut scratch, &mut centre);
            for i in 0..n * n {
                let (x, y) = (
                    (i % n) as f64 / (n - 1) as f64,
                    (i / n) as f64 / (n - 1) as f64,
                );
                tape.eval_into(at(x, y), &mut scratch, &mut point);
                let d = ((point[0] - centre[0]).powi(2)
                    + (point[1] - centre[1]).powi(2)
                    + (point[2] - centre[2]).powi(2))
                .sqrt();
                if d.is_finite() {
                    reach = reach.max(d);
                }
            }
            reaches.push(reach * BOUNDS_MARGIN);
        }
        reaches
    }

    /// The plane n · p = d (|n| = 1) the face lies in, if it lies in one: every
    /// sampled normal parallel to the largest and every sampled point on it.
    pub fn plane(&self, graph: &Graph, ranges: &[Range; 3]) -> Option<([f64; 3], f64)> {
        let normals: Vec<[f64; 3]> = self.normals(graph, ranges).into_iter().flatten().collect();
        let length = |n: &[f64; 3]| (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let largest = normals
            .iter()
            .max_by(|a, b| length(a).total_cmp(&length(b)))?;
        let n = unit(Some(*largest))?;
        let parallel = normals.iter().all(|m| {
            let len = length(m);
            len <= 1e-12 || (m[0] * n[0] + m[1] * n[1] + m[2] * n[2]).abs() >= (1.0 - 1e-9) * len
        });
        if !parallel {
            return None;
        }
        let tape = Tape::new(graph, &self.point);
        let [pa, pb] = self.id.free();
        let k = BOUNDS_SAMPLES;
        let points: Vec<Vec<f64>> = (0..k * k)
            .map(|i| {
                let mut at = [0.0; 3];
                at[self.id.fixed as usize] = self.value;
                at[pa as usize] = ranges[pa as usize].lerp((i % k) as f64 / (k - 1) as f64);
                at[pb as usize] = ranges[pb as usize].lerp((i / k) as f64 / (k - 1) as f64);
                tape.eval(at)
            })
            .filter(|p| p.iter().all(|c| c.is_finite()))
            .collect();
        let offset = |p: &Vec<f64>| p[0] * n[0] + p[1] * n[1] + p[2] * n[2];
        let d = offset(points.first()?);
        let size = points
            .iter()
            .map(|p| (offset(p) - d).abs())
            .fold(0.0, f64::max);
        let scale = 1.0
            + points
                .iter()
                .map(|p| p.iter().map(|c| c.abs()).fold(0.0, f64::max))
                .fold(0.0, f64::max);
        (size <= 1e-9 * scale).then_some((n, d))
    }

    /// The nine outputs in order: point, ∂/∂a, ∂/∂b.
    pub fn outputs(&self) -> [NodeId; 9] {
        let [p, a, b] = [self.point, self.d_a, self.d_b];
        [p[0], p[1], p[2], a[0], a[1], a[2], b[0], b[1], b[2]]
    }
}

impl Solid {
    pub fn range(&self, p: Param) -> Range {
        self.ranges[p as usize]
    }

    /// The value of a face's fixed parameter.
    pub fn face_value(&self, id: FaceId) -> f64 {
        let r = self.range(id.fixed);
        if id.end == End::Lo {
            r.lo
        } else {
            r.hi
        }
    }

    /// `u=0`, `v=3.141592653589793`: the face named by its fixed parameter.
    pub fn face_name(&self, id: FaceId) -> String {
        format!("{}={}", id.fixed.name(), self.face_value(id))
    }

    /// Specialises the solid to one face (adds the face's nodes to the graph).
    pub fn face(&mut self, id: FaceId) -> Face {
        let value = self.face_value(id);
        let p = self.graph.substitute(&self.point, id.fixed, value);
        let point = [p[0], p[1], p[2]];
        let [a, b] = id.free();
        let d = |g: &mut Graph, q: Param| point.map(|c| g.derivative(c, q));
        let d_a = d(&mut self.graph, a);
        let d_b = d(&mut self.graph, b);
        Face {
            id,
            value,
            point,
            d_a,
            d_b,
        }
    }

    /// How each face is intersected, in the paper's order: its shape, or a
    /// seam when the two faces of a parameter coincide.
    pub fn face_kinds(&mut self) -> [FaceKind; 6] {
        let faces = self.faces();
        let radius = self.bounds().radius;
        let area = 1e-9 * radius.powi(2);
        let polygon = 1e-9 * radius;
        let mut kinds = [FaceKind::Curved; 6];
        for (k, face) in faces.iter().enumerate() {
            let no_area = face
                .normals(&self.graph, &self.ranges)
                .iter()
                .flatten()
                .all(|n| n.iter().map(|c| c * c).sum::<f64>().sqrt() <= area);
            kinds[k] = match face.kind(&self.graph) {
                _ if no_area => FaceKind::Degenerate,
                FaceKind::Bilinear
                    if face.is_convex_polygon(&self.graph, &self.ranges, polygon) =>
                {
                    FaceKind::Plane
                }
                FaceKind::Curved if face.plane(&self.graph, &self.ranges).is_some() => {
                    FaceKind::Flat
                }
                kind => kind,
            };
        }
        for p in Param::ALL {
            let (lo, hi) = (&faces[2 * p as usize], &faces[2 * p as usize + 1]);
            if self.same_points(lo, hi) {
                kinds[2 * p as usize] = FaceKind::Seam;
                kinds[2 * p as usize + 1] = FaceKind::Seam;
            }
        }
        kinds
    }

    /// Whether two faces of one parameter give the same point at every
    /// sample of their (shared) free parameters.
    fn same_points(&self, lo: &Face, hi: &Face) -> bool {
        let (tlo, thi) = (
            Tape::new(&self.graph, &lo.point),
            Tape::new(&self.graph, &hi.point),
        );
        let tolerance = 1e-9 * (1.0 + self.bounds().radius);
        let [pa, pb] = lo.id.free();
        let n = BOUNDS_SAMPLES;
        (0..n * n).all(|i| {
            let mut at = [0.0; 3];
            at[pa as usize] = self.ranges[pa as usize].lerp((i % n) as f64 / (n - 1) as f64);
            at[pb as usize] = self.ranges[pb as usize].lerp((i / n) as f64 / (n - 1) as f64);
            let (mut x, mut y) = (at, at);
            x[lo.id.fixed as usize] = lo.value;
            y[hi.id.fixed as usize] = hi.value;
            let (a, b) = (tlo.eval(x), thi.eval(y));
            (0..3).all(|k| (a[k] - b[k]).abs() <= tolerance)
        })
    }

    /// All six faces in the paper's order.
    pub fn faces(&mut self) -> Vec<Face> {
        FaceId::ALL.iter().map(|&id| self.face(id)).collect()
    }

    /// The Jacobian ∂M/∂(u, v, w) as columns.
    pub fn jacobian(&mut self) -> [Vec3; 3] {
        Param::ALL.map(|q| self.point.map(|c| self.graph.derivative(c, q)))
    }

    /// A tape evaluating M.
    pub fn point_tape(&self) -> Tape {
        Tape::new(&self.graph, &self.point)
    }

    /// Newton cells along u, v, w for finding the parameters of a point
    /// inside the solid (sections): along each parameter as many as the
    /// faces with it free have, at most `MAX_INTERIOR_CELLS`.
    pub fn interior_cells(&mut self) -> [u32; 3] {
        let faces = self.faces();
        let mut cells = [2u32; 3];
        for face in &faces {
            let along = face.cells(&self.graph, &self.ranges);
            for (p, n) in face.id.free().into_iter().zip(along) {
                cells[p as usize] = cells[p as usize].max(n);
            }
        }
        cells.map(|n| n.min(MAX_INTERIOR_CELLS))
    }

    /// The solid's volume: ∫|det ∂M/∂(u, v, w)| over the parameter box, by
    /// Gauss–Legendre quadrature (exact where M is one-to-one inside the
    /// box; a point set covered twice counts twice).
    pub fn volume(&mut self) -> f64 {
        // 4-point Gauss–Legendre nodes and weights on [-1, 1].
        const NODES: [f64; 4] = [
            -0.861_136_311_594_053,
            -0.339_981_043_584_856,
            0.339_981_043_584_856,
            0.861_136_311_594_053,
        ];
        const WEIGHTS: [f64; 4] = [
            0.347_854_845_137_454,
            0.652_145_154_862_546,
            0.652_145_154_862_546,
            0.347_854_845_137_454,
        ];
        const PIECES: usize = 12;
        let columns = self.jacobian();
        let tape = Tape::new(&self.graph, &columns.concat());
        let axis = |r: Range| -> Vec<(f64, f64)> {
            let h = r.width() / PIECES as f64;
            (0..PIECES)
                .flat_map(|i| {
                    let mid = r.lo + (i as f64 + 0.5) * h;
                    NODES
                        .iter()
                        .zip(WEIGHTS)
                        .map(move |(x, w)| (mid + 0.5 * h * x, 0.5 * h * w))
                })
                .collect()
        };
        let [us, vs, ws] = self.ranges.map(axis);
        let (mut scratch, mut j) = (Vec::new(), [0.0; 9]);
        let mut sum = 0.0;
        for &(u, wu) in &us {
            for &(v, wv) in &vs {
                for &(w, ww) in &ws {
                    tape.eval_into([u, v, w], &mut scratch, &mut j);
                    let det = j[0] * (j[4] * j[8] - j[5] * j[7])
                        - j[3] * (j[1] * j[8] - j[2] * j[7])
                        + j[6] * (j[1] * j[5] - j[2] * j[4]);
                    if det.is_finite() {
                        sum += det.abs() * wu * wv * ww;
                    }
                }
            }
        }
        sum
    }

    /// Node counts for `tpps check --stats`: M alone, then M together with
    /// its three partial derivatives.
    pub fn stats(&mut self) -> SolidStats {
        let m_nodes = self.graph.reachable(&self.point).len();
        let jac = self.jacobian();
        let mut roots = self.point.to_vec();
        roots.extend(jac.iter().flatten());
        let with_derivatives = self.graph.reachable(&roots).len();
        let faces = self.faces();
        let face_nodes = faces
            .iter()
            .map(|f| self.graph.reachable(&f.outputs()).len())
            .collect();
        SolidStats {
            m_nodes,
            with_derivatives,
            face_nodes,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct SolidStats {
    pub m_nodes: usize,
    pub with_derivatives: usize,
    /// Per face, point and both partials together.
    pub face_nodes: Vec<usize>,
}

/// An axis-aligned box and the sphere around it, sampled from M.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: [f64; 3],
    pub max: [f64; 3],
    pub center: [f64; 3],
    pub radius: f64,
}

/// A face's partials at a point and their cross product.
#[derive(Clone, Copy)]
struct Frame {
    normal: Option<[f64; 3]>,
    tangents: [Option<[f64; 3]>; 2],
}

/// The unit vector along `c`, if it has a direction.
fn unit(c: Option<[f64; 3]>) -> Option<[f64; 3]> {
    let c = c?;
    let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    (len > 1e-12).then(|| c.map(|x| x / len))
}

/// Turning, in degrees, of the normal or a parameter line per Newton cell
/// of a curved or flat face. Newton converges from a cell's centre over 45°
/// on every example (no wrong pixel in the accuracy bench); fewer cells are
/// fewer evaluations a pixel (with 20° cells the curved examples took up
/// to 2.8× as long on lavapipe).
pub const CELL_TURN: f64 = 45.0;
/// Newton cells per parameter of a face, at most.
pub const MAX_CELLS: u32 = 16;
/// Newton cells per side of a block: a ray that passes clear of a block
/// skips its cells after one evaluation.
pub const BLOCK_CELLS: u32 = 4;
/// Newton cells per parameter inside the solid, at most (their cube is the
/// work of one point in the worst case).
pub const MAX_INTERIOR_CELLS: u32 = 8;

/// Samples per parameter of a Newton cell for [`Face::reach`].
const CELL_SAMPLES: usize = 5;
/// Samples per parameter for [`Solid::bounds`].
pub(crate) const BOUNDS_SAMPLES: usize = 17;
/// Sampling misses bulges between samples: the sphere is this much larger.
const BOUNDS_MARGIN: f64 = 1.05;

impl Solid {
    /// The bounding box and sphere of the solid, from M sampled on a grid
    /// over the parameter box (non-finite samples are skipped).
    pub fn bounds(&self) -> Bounds {
        let n = BOUNDS_SAMPLES;
        let samples = (0..n * n * n).map(|i| {
            let idx = [i % n, (i / n) % n, i / (n * n)];
            [0, 1, 2].map(|k| self.ranges[k].lerp(idx[k] as f64 / (n - 1) as f64))
        });
        Bounds::of_samples(&self.point_tape(), samples)
    }
}

impl Bounds {
    /// The box and sphere around the finite values of a point tape at the
    /// samples; the unit sphere at the origin when none is finite.
    fn of_samples(tape: &Tape, samples: impl Iterator<Item = [f64; 3]>) -> Bounds {
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        let mut scratch = Vec::new();
        let mut out = [0.0; 3];
        for at in samples {
            tape.eval_into(at, &mut scratch, &mut out);
            if out.iter().all(|c| c.is_finite()) {
                for k in 0..3 {
                    min[k] = min[k].min(out[k]);
                    max[k] = max[k].max(out[k]);
                }
            }
        }
        if min[0] > max[0] {
            return Bounds {
                min: [-1.0; 3],
                max: [1.0; 3],
                center: [0.0; 3],
                radius: 1.0,
            };
        }
        let center = [0, 1, 2].map(|k| 0.5 * (min[k] + max[k]));
        let half: f64 = (0..3)
            .map(|k| (max[k] - center[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        Bounds {
            min,
            max,
            center,
            radius: (half * BOUNDS_MARGIN).max(1e-6),
        }
    }
}
