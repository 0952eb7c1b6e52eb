//! The CPU renderer: the exact method of `shaders/exact.wgsl` in f64 over
//! the symbolic core's tapes, one rayon task per image row. It is the oracle
//! the GPU is tested against, and the fallback without one. Its Newton runs
//! and closed forms are the shader's, step for step; the order it tries
//! them in, and the cells it culls, use tables the shader has no cheap room
//! for (see `CellBox` and `trace_between`).

use super::camera::Camera;
use super::section::Plane;
use super::shading::{shade, Hit, SECTION_FACE};
use super::{Image, Progress, RenderOptions};
use crate::expr::Tape;
use crate::intersect::{cross, dot, norm, normalize, sub, V3};
use crate::shader::exact_method::*;
use crate::solid::{Bounds, FaceId, FaceKind, Range, Solid, BLOCK_CELLS};
use rayon::prelude::*;

struct FaceTape {
    id: FaceId,
    value: f64,
    kind: FaceKind,
    sphere: Bounds,
    /// Newton cells along a and b.
    grid: [u32; 2],
    /// The plane n · p = d of a flat face.
    plane: Option<(V3, f64)>,
    tape: Tape,
    /// M alone, for culling cells.
    point_tape: Tape,
    /// M and its partials at the corners of the parameter box (lo lo, hi lo,
    /// lo hi, hi hi), evaluated once: all a bilinear patch needs.
    corners: [FaceEval; 4],
    /// A plane face's polygon, built once from the corners.
    polygon: Option<Polygon>,
    /// The Newton cells (row by row along a) and their blocks of
    /// `BLOCK_CELLS` × `BLOCK_CELLS`, on curved and flat faces: what is the
    /// same for every ray, found once (the shader, which has no cheap
    /// tables, evaluates the centres per ray and takes the largest reach for
    /// every cell).
    cells: Vec<Cell>,
    blocks: Vec<Block>,
}

/// A Newton cell: M and its partials at its centre, how far its points lie
/// from the centre at most, its box in the frame of its centre (None where
/// the frame degenerates: the sphere of its reach stands alone there), and
/// its quarters (lo lo, hi lo, lo hi, hi hi), for the rays that meet the
/// cell nearly edge-on.
#[derive(Clone, Copy)]
struct Cell {
    centre: FaceEval,
    reach: f64,
    cell_box: Option<CellBox>,
    quarters: [Quarter; 4],
}

/// A block of cells: M at its centre, and how far its points lie from it.
#[derive(Clone, Copy)]
struct Block {
    centre: V3,
    reach: f64,
}

/// A quarter of a Newton cell: M and its partials at its centre, and its box.
#[derive(Clone, Copy)]
struct Quarter {
    centre: FaceEval,
    cell_box: Option<CellBox>,
}

impl FaceTape {
    /// Fills `cells` and `blocks` over the face's parameter box, with the
    /// sampled reach of each cell and each block.
    fn evaluate_cells(
        &mut self,
        fbox: FaceBox,
        reach: &[f64],
        block_reach: &[f64],
        scratch: &mut Vec<f64>,
    ) {
        let grid = self.grid;
        let centre = |region: &Region, scratch: &mut Vec<f64>| {
            let [a, b] = region.centre();
            self.eval(a, b, scratch)
        };
        // The cell's samples, n × n with n odd: each quarter's are the
        // (n + 1) / 2 a side that it shares with the cell.
        let n = BOX_SAMPLES;
        let half = n.div_ceil(2);
        let cells = reach
            .iter()
            .enumerate()
            .map(|(c, &reach)| {
                let region = cell_region(self, fbox, c);
                let points: Vec<V3> = (0..n * n)
                    .map(|s| {
                        let x = [s % n, s / n].map(|i| i as f64 / (n - 1) as f64);
                        let [a, b] = [0, 1].map(|k| region.lo[k] + x[k] * region.size[k]);
                        self.point(a, b, scratch)
                    })
                    .collect();
                let quarters = [0, 1, 2, 3].map(|q| {
                    let first = [q % 2, q / 2].map(|k| k * (half - 1));
                    let centre = centre(&region.quarter(q), scratch);
                    let own: Vec<V3> = (0..half * half)
                        .map(|s| points[(first[1] + s / half) * n + first[0] + s % half])
                        .collect();
                    Quarter {
                        centre,
                        cell_box: CellBox::around(&centre, &own, half),
                    }
                });
                let centre = centre(&region, scratch);
                Cell {
                    centre,
                    reach,
                    cell_box: CellBox::around(&centre, &points, n),
                    quarters,
                }
            })
            .collect();
        let size = cell_region(self, fbox, 0).size;
        let blocks = grid.map(|c| c.div_ceil(BLOCK_CELLS));
        self.blocks = block_reach
            .iter()
            .enumerate()
            .map(|(b, &reach)| {
                let b = b as u32;
                let first = [b % blocks[0], b / blocks[0]].map(|x| x * BLOCK_CELLS);
                let last = [0, 1].map(|k| (first[k] + BLOCK_CELLS).min(grid[k]));
                let [a, b] =
                    [0, 1].map(|k| fbox.lo[k] + 0.5 * (first[k] + last[k]) as f64 * size[k]);
                Block {
                    centre: self.point(a, b, scratch),
                    reach,
                }
            })
            .collect();
        self.cells = cells;
    }

    /// Pushes, as candidates of face `index`, the cells whose centre (and
    /// whose block's centre) the ray passes `near` and that `key` orders
    /// (None: culled).
    fn near_cells(
        &self,
        index: usize,
        near: impl Fn(V3, f64) -> bool,
        key: impl Fn(usize) -> Option<f64>,
        out: &mut Vec<Candidate>,
    ) {
        let grid = self.grid;
        let blocks = grid.map(|c| c.div_ceil(BLOCK_CELLS));
        for (b, block) in (0..).zip(&self.blocks) {
            if !near(block.centre, block.reach) {
                continue;
            }
            let first = [b % blocks[0], b / blocks[0]].map(|x| x * BLOCK_CELLS);
            let last = [0, 1].map(|k| (first[k] + BLOCK_CELLS).min(grid[k]));
            for j in first[1]..last[1] {
                for i in first[0]..last[0] {
                    let cell = (j * grid[0] + i) as usize;
                    if !near(self.cells[cell].centre.point, self.cells[cell].reach) {
                        continue;
                    }
                    if let Some(along) = key(cell) {
                        out.push(Candidate {
                            along,
                            face: index,
                            cell: Some(cell),
                        });
                    }
                }
            }
        }
    }

    fn params(&self, a: f64, b: f64) -> [f64; 3] {
        let [pa, pb] = self.id.free();
        let mut params = [0.0; 3];
        params[self.id.fixed as usize] = self.value;
        params[pa as usize] = a;
        params[pb as usize] = b;
        params
    }

    fn point(&self, a: f64, b: f64, scratch: &mut Vec<f64>) -> V3 {
        let mut out = [0.0; 3];
        self.point_tape
            .eval_into(self.params(a, b), scratch, &mut out);
        out
    }

    fn eval(&self, a: f64, b: f64, scratch: &mut Vec<f64>) -> FaceEval {
        let mut out = [0.0; 9];
        self.tape.eval_into(self.params(a, b), scratch, &mut out);
        FaceEval {
            point: [out[0], out[1], out[2]],
            d_a: [out[3], out[4], out[5]],
            d_b: [out[6], out[7], out[8]],
        }
    }
}

/// How the exact method searches, for the renderer and for references.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// Newton cells per free parameter, in place of each face's own (which
    /// follow its curvature).
    pub cells: Option<u32>,
    pub max_steps: u32,
    /// Newton gives up on a cell after this many steps in a row that want
    /// to leave it.
    pub patience: u32,
    /// Use the closed forms for planes and bilinear patches; without it every
    /// face runs Newton (the brute-force reference).
    pub specialise: bool,
}

impl Search {
    /// What the shader does (`exact_method` in src/shader/mod.rs).
    pub const SHADER: Search = Search {
        cells: None,
        max_steps: MAX_STEPS,
        patience: PATIENCE,
        specialise: true,
    };

    /// A dense, slow search: the high-precision reference of the accuracy
    /// harness.
    pub const REFERENCE: Search = Search {
        cells: Some(12),
        max_steps: 40,
        patience: u32::MAX,
        specialise: false,
    };
}

/// A solid prepared for ray casting on the CPU.
pub struct CpuRenderer {
    faces: Vec<FaceTape>,
    /// The faces in the order they are traced: those with closed forms
    /// first (as in the shader), so that their hit culls the searches, then
    /// the flat ones, then the curved ones (whose cells are gathered and
    /// searched together).
    order: Vec<usize>,
    /// M and its partials along u, v, w, for points inside (sections).
    interior: Tape,
    interior_cells: [u32; 3],
    ranges: [Range; 3],
    bounds: Bounds,
    search: Search,
}

#[derive(Clone, Copy)]
struct FaceEval {
    point: V3,
    d_a: V3,
    d_b: V3,
}

/// What a ray may meet: a Newton cell of a face, or a whole flat face (no
/// cell) at t = `along`. `along` orders the search: where the ray enters the
/// cell's box, or meets the plane; among a flat face's cells, the squared
/// distance of the cell's centre from the ray's point on the plane.
struct Candidate {
    along: f64,
    face: usize,
    cell: Option<usize>,
}

/// What Newton solves for besides the free parameters: t along the ray, or
/// nothing on a flat face, where t is the plane's and the plane's normal
/// takes the ray's place in the Jacobian.
#[derive(Clone, Copy, PartialEq)]
enum Aim {
    Ray,
    Plane { t: f64, normal: V3 },
}

/// One thread's working memory for its rays.
#[derive(Default)]
struct Scratch {
    values: Vec<f64>,
    cells: Vec<Candidate>,
    flat_cells: Vec<Candidate>,
}

/// A face's parameter box, as `FaceBox` in the shader.
#[derive(Clone, Copy)]
struct FaceBox {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl FaceBox {
    /// Whether `ab` is on the face, within the edge tolerance.
    fn holds(&self, ab: [f64; 2]) -> bool {
        (0..2).all(|k| {
            let slack = EDGE_TOLERANCE * (self.hi[k] - self.lo[k]);
            ab[k] >= self.lo[k] - slack && ab[k] <= self.hi[k] + slack
        })
    }
}

/// A candidate solution: free parameters, t, and the face's normal there
/// (∂M/∂a × ∂M/∂b, unnormalised).
#[derive(Clone, Copy)]
struct Root {
    ab: [f64; 2],
    t: f64,
    normal: V3,
}

impl CpuRenderer {
    pub fn new(solid: &Solid) -> CpuRenderer {
        CpuRenderer::with_search(solid, Search::SHADER)
    }

    pub fn with_search(solid: &Solid, search: Search) -> CpuRenderer {
        let mut solid = solid.clone();
        let kinds = solid.face_kinds();
        let bounds = solid.bounds();
        let radius = bounds.radius;
        let faces: Vec<FaceTape> = FaceId::ALL
            .iter()
            .zip(kinds)
            .map(|(&id, kind)| {
                let face = solid.face(id);
                let [ra, rb] = id.free().map(|p| solid.ranges[p as usize]);
                let grid = search
                    .cells
                    .map_or_else(|| face.cells(&solid.graph, &solid.ranges), |n| [n, n]);
                let mut tape = FaceTape {
                    id,
                    value: face.value,
                    kind,
                    sphere: face.bounds(&solid.graph, &solid.ranges),
                    grid,
                    plane: (kind == FaceKind::Flat)
                        .then(|| face.plane(&solid.graph, &solid.ranges))
                        .flatten(),
                    tape: Tape::new(&solid.graph, &face.outputs()),
                    point_tape: Tape::new(&solid.graph, &face.point),
                    corners: [FaceEval {
                        point: [0.0; 3],
                        d_a: [0.0; 3],
                        d_b: [0.0; 3],
                    }; 4],
                    polygon: None,
                    cells: Vec::new(),
                    blocks: Vec::new(),
                };
                let mut scratch = Vec::new();
                tape.corners = [
                    (ra.lo, rb.lo),
                    (ra.hi, rb.lo),
                    (ra.lo, rb.hi),
                    (ra.hi, rb.hi),
                ]
                .map(|(a, b)| tape.eval(a, b, &mut scratch));
                if matches!(kind, FaceKind::Curved | FaceKind::Flat) || !search.specialise {
                    let fbox = FaceBox {
                        lo: [ra.lo, rb.lo],
                        hi: [ra.hi, rb.hi],
                    };
                    let reach = face.reaches(&solid.graph, &solid.ranges, grid, 1);
                    let block_reach = face.reaches(&solid.graph, &solid.ranges, grid, BLOCK_CELLS);
                    tape.evaluate_cells(fbox, &reach, &block_reach, &mut scratch);
                }
                tape.polygon = (kind == FaceKind::Plane)
                    .then(|| Polygon::new(tape.corners.map(|c| c.point), radius));
                tape
            })
            .collect();
        let jacobian = solid.jacobian();
        let mut interior = solid.point.to_vec();
        interior.extend(jacobian.iter().flatten());
        let mut order: Vec<usize> = (0..faces.len()).collect();
        order.sort_by_key(|&k: &usize| match faces[k].kind {
            FaceKind::Plane | FaceKind::Bilinear => 0,
            FaceKind::Flat => 1,
            _ => 2,
        });
        CpuRenderer {
            faces,
            order,
            interior: Tape::new(&solid.graph, &interior),
            interior_cells: solid.interior_cells(),
            ranges: solid.ranges,
            bounds,
            search,
        }
    }

    pub fn render(&self, camera: &Camera, options: &RenderOptions, progress: &Progress) -> Image {
        let frame = camera.frame();
        let (w, h) = (camera.width as usize, camera.height as usize);
        let n = options.samples.max(1);
        let rows: Vec<Vec<u8>> = (0..h)
            .into_par_iter()
            .map(|r| {
                let mut scratch = Scratch::default();
                let mut row = Vec::with_capacity(4 * w);
                for c in 0..w {
                    let mut sum = [0.0; 3];
                    for sy in 0..n {
                        for sx in 0..n {
                            let ox = (sx as f64 + 0.5) / n as f64 - 0.5;
                            let oy = (sy as f64 + 0.5) / n as f64 - 0.5;
                            let dir =
                                camera.direction(&frame, c as f64 + 0.5 + ox, r as f64 + 0.5 + oy);
                            let hit = match &options.section {
                                Some(plane) => self.trace_cut(camera.eye, dir, plane, &mut scratch),
                                None => self.trace(camera.eye, dir, &mut scratch),
                            };
                            let rgb = shade(&hit, &frame, options.shade, &options.style);
                            for k in 0..3 {
                                sum[k] += rgb[k];
                            }
                        }
                    }
                    let count = (n * n) as f64;
                    row.extend(sum.map(|s| super::to_byte(s / count)));
                    row.push(255);
                }
                progress.advance(1);
                row
            })
            .collect();
        Image {
            width: camera.width,
            height: camera.height,
            rgba: rows.concat(),
        }
    }

    fn face_box(&self, face: &FaceTape) -> FaceBox {
        let [pa, pb] = face.id.free();
        let (ra, rb) = (self.ranges[pa as usize], self.ranges[pb as usize]);
        FaceBox {
            lo: [ra.lo, rb.lo],
            hi: [ra.hi, rb.hi],
        }
    }

    /// The nearest hit along the ray: as `trace_exact` in the shader.
    fn trace(&self, origin: V3, dir: V3, scratch: &mut Scratch) -> Hit {
        self.trace_between(origin, dir, 0.0, 1e30, scratch)
    }

    /// The nearest hit with t in [t_lo, t_hi): as `trace_between`.
    fn trace_between(
        &self,
        origin: V3,
        dir: V3,
        t_lo: f64,
        t_hi: f64,
        scratch: &mut Scratch,
    ) -> Hit {
        let mut best = Hit {
            t: t_hi,
            ..Hit::MISS
        };
        let Some((enter, leave)) = sphere_span(origin, dir, &self.bounds) else {
            return Hit::MISS;
        };
        let t_near = enter.max(t_lo);
        if t_near > leave || t_near >= t_hi {
            return Hit::MISS;
        }
        let (mut steps, mut solves) = (0, 0);
        // Found at the first bilinear face, if any.
        let mut across_ray = None;
        let Scratch {
            values,
            cells,
            flat_cells,
        } = scratch;
        cells.clear();
        for &index in &self.order {
            let face = &self.faces[index];
            // No face whose sphere the ray misses, or enters beyond the best
            // hit, can hold a nearer one.
            if !enters_before(origin, dir, &face.sphere, best.t) {
                continue;
            }
            let fbox = self.face_box(face);
            match self.kind(face) {
                // Not boundary, or no area: never hit (as in the shader).
                FaceKind::Seam | FaceKind::Degenerate => {}
                FaceKind::Plane => {
                    let polygon = face.polygon.as_ref().expect("a plane face has its polygon");
                    match polygon.hit(origin, dir) {
                        Some(t) if t >= t_near && t < best.t => {
                            best.t = t;
                            best.face = Some(index);
                            best.normal = facing_normal(polygon.normal, dir);
                        }
                        _ => {}
                    }
                    steps += 1;
                    solves += 1;
                }
                FaceKind::Bilinear => {
                    for root in self
                        .bilinear_roots(
                            face,
                            fbox,
                            origin,
                            dir,
                            *across_ray.get_or_insert_with(|| across(dir)),
                        )
                        .into_iter()
                        .flatten()
                    {
                        Self::consider(&mut best, index, fbox, root, t_near, dir);
                    }
                    steps += 1;
                    solves += 1;
                }
                // A flat face meets the ray once, at its plane: it is
                // searched in turn with the curved faces' cells.
                FaceKind::Flat => {
                    let (normal, d) = face.plane.expect("a flat face has its plane");
                    let t = (d - dot(normal, origin)) / dot(normal, dir);
                    if t >= t_near && t < best.t {
                        cells.push(Candidate {
                            along: t,
                            face: index,
                            cell: None,
                        });
                    }
                    solves += face.grid[0] * face.grid[1];
                }
                FaceKind::Curved => {
                    let key = |cell: usize| match &face.cells[cell].cell_box {
                        Some(cell) => cell.entry_before(origin, dir, best.t),
                        None => Some(
                            dot(sub(face.cells[cell].centre.point, origin), dir)
                                - face.cells[cell].reach,
                        ),
                    };
                    // The squared distance of the centre from the ray is
                    // its squared distance from the origin less t² (the
                    // direction is a unit vector).
                    let near = |centre: V3, reach: f64| {
                        let gap = sub(centre, origin);
                        let t = dot(gap, dir);
                        dot(gap, gap) - t * t <= reach * reach && t - reach < best.t
                    };
                    face.near_cells(index, near, key, cells);
                    solves += face.grid[0] * face.grid[1];
                }
            }
        }
        // The cells of the curved faces that the ray nears, and the flat
        // faces it meets, nearest first over all of them (by where the ray
        // enters a cell's box, or meets the plane), so that a root found
        // early culls what lies behind it on every face. (The shader,
        // without cheap arrays, searches them face by face.)
        cells.sort_unstable_by(|p, q| p.along.total_cmp(&q.along));
        for candidate in cells.iter() {
            if candidate.along >= best.t {
                break;
            }
            let face = &self.faces[candidate.face];
            let fbox = self.face_box(face);
            let index = candidate.face;
            steps += match candidate.cell {
                Some(cell) => {
                    let limit = best.t;
                    let mut keep = |root| Self::consider(&mut best, index, fbox, root, t_near, dir);
                    self.cell_roots(face, fbox, cell, origin, dir, limit, values, &mut keep)
                }
                None => {
                    let (root, n) = self.flat_root(
                        index,
                        fbox,
                        origin,
                        dir,
                        candidate.along,
                        flat_cells,
                        values,
                    );
                    if let Some(root) = root {
                        Self::consider(&mut best, index, fbox, root, t_near, dir);
                    }
                    n
                }
            };
        }
        best.iterations = steps;
        best.solves = solves;
        best
    }

    /// How the face is searched: its kind, or Newton everywhere for the
    /// brute-force reference.
    fn kind(&self, face: &FaceTape) -> FaceKind {
        match (self.search.specialise, face.kind) {
            (true, kind) => kind,
            (false, _) => FaceKind::Curved,
        }
    }

    /// Keeps `root` when it is on the face, in front and nearer than the best.
    fn consider(best: &mut Hit, index: usize, fbox: FaceBox, root: Root, t_near: f64, dir: V3) {
        if fbox.holds(root.ab) && root.t >= t_near && root.t < best.t {
            best.t = root.t;
            best.face = Some(index);
            best.normal = facing_normal(root.normal, dir);
        }
    }

    /// The roots on a bilinear patch P + sA + rB + srC, s, r in [0, 1]:
    /// projected on two axes across the ray it is a quadratic in s.
    fn bilinear_roots(
        &self,
        face: &FaceTape,
        fbox: FaceBox,
        origin: V3,
        dir: V3,
        across: [V3; 2],
    ) -> [Option<Root>; 2] {
        let [p00, p10, p01, p11] = face.corners.map(|c| c.point);
        let a = sub(p10, p00);
        let b = sub(p01, p00);
        let c = [0, 1, 2].map(|k| p11[k] - p10[k] - p01[k] + p00[k]);
        let [e1, e2] = across;
        let o = sub(p00, origin);
        let k = [dot(e1, o), dot(e1, a), dot(e1, b), dot(e1, c)];
        let l = [dot(e2, o), dot(e2, a), dot(e2, b), dot(e2, c)];
        let q2 = k[1] * l[3] - l[1] * k[3];
        let q1 = k[0] * l[3] + k[1] * l[2] - l[0] * k[3] - l[1] * k[2];
        let q0 = k[0] * l[2] - l[0] * k[2];
        let scale = q0.abs().max(q1.abs()).max(q2.abs());
        let mut s = [None; 2];
        if q2.abs() <= 1e-6 * scale {
            if q1 != 0.0 {
                s[0] = Some(-q0 / q1);
            }
        } else {
            let disc = q1 * q1 - 4.0 * q2 * q0;
            if disc >= 0.0 {
                let q = -0.5 * (q1 + if q1 >= 0.0 { disc.sqrt() } else { -disc.sqrt() });
                s[0] = Some(q / q2);
                if q != 0.0 {
                    s[1] = Some(q0 / q);
                }
            }
        }
        // Only the roots on the face are finished (their point, t and
        // normal).
        s.map(|si| {
            let si = si?;
            let (dk, dl) = (k[2] + k[3] * si, l[2] + l[3] * si);
            let r = if dk.abs() >= dl.abs() {
                -(k[0] + k[1] * si) / dk
            } else {
                -(l[0] + l[1] * si) / dl
            };
            let ab = [
                fbox.lo[0] + si * (fbox.hi[0] - fbox.lo[0]),
                fbox.lo[1] + r * (fbox.hi[1] - fbox.lo[1]),
            ];
            if !fbox.holds(ab) {
                return None;
            }
            let point = [0, 1, 2].map(|j| p00[j] + a[j] * si + b[j] * r + c[j] * si * r);
            let along_s = [0, 1, 2].map(|j| a[j] + c[j] * r);
            let along_r = [0, 1, 2].map(|j| b[j] + c[j] * si);
            Some(Root {
                ab,
                t: dot(sub(point, origin), dir),
                normal: cross(along_s, along_r),
            })
        })
    }

    /// The root of flat face `index`, where the ray meets its plane at `t`, if
    /// that point is on the face. Only the point's parameters are solved for,
    /// cell by cell from the nearest to the point, with the plane's normal in
    /// place of the ray's direction. `cells` is working memory.
    #[allow(clippy::too_many_arguments)]
    fn flat_root(
        &self,
        index: usize,
        fbox: FaceBox,
        origin: V3,
        dir: V3,
        t: f64,
        cells: &mut Vec<Candidate>,
        values: &mut Vec<f64>,
    ) -> (Option<Root>, u32) {
        let face = &self.faces[index];
        let (normal, _) = face.plane.expect("a flat face has its plane");
        let x = ray_at(origin, dir, t);
        let near = |centre: V3, reach: f64| {
            let gap = sub(centre, x);
            dot(gap, gap) <= reach * reach
        };
        let key = |cell: usize| match &face.cells[cell].cell_box {
            Some(cell) if !cell.holds(x) => None,
            _ => {
                let gap = sub(face.cells[cell].centre.point, x);
                Some(dot(gap, gap))
            }
        };
        cells.clear();
        face.near_cells(index, near, key, cells);
        cells.sort_unstable_by(|p, q| p.along.total_cmp(&q.along));
        let mut steps = 0;
        for cell in cells.iter().filter_map(|candidate| candidate.cell) {
            let aim = Aim::Plane { t, normal };
            let region = cell_region(face, fbox, cell);
            let centre = face.cells[cell].centre;
            let (root, n) = self.newton(face, region, centre, origin, dir, aim, values);
            steps += n;
            // The plane meets the ray once: a root on the face ends the
            // search.
            if let Some(root) = root.filter(|root| fbox.holds(root.ab)) {
                return (Some(root), steps);
            }
        }
        (None, steps)
    }

    /// Newton along the ray in one cell, from its centre; and again in each
    /// of its quarters whose box the ray enters before `limit` when the ray
    /// meets the cell nearly edge-on (at its centre or at the root): there
    /// the ray may cross the cell twice, and Newton from a centre turned
    /// away from the ray finds one of the roots, or none. Hands every root
    /// to `keep`; returns the steps taken.
    #[allow(clippy::too_many_arguments)]
    fn cell_roots(
        &self,
        face: &FaceTape,
        fbox: FaceBox,
        cell: usize,
        origin: V3,
        dir: V3,
        limit: f64,
        values: &mut Vec<f64>,
        keep: &mut impl FnMut(Root),
    ) -> u32 {
        let region = cell_region(face, fbox, cell);
        let centre = face.cells[cell].centre;
        let (root, mut steps) = self.newton(face, region, centre, origin, dir, Aim::Ray, values);
        let again = edge_on(cross(centre.d_a, centre.d_b), dir)
            || root.is_some_and(|root| edge_on(root.normal, dir));
        if let Some(root) = root {
            keep(root);
        }
        if !again {
            return steps;
        }
        for (q, quarter) in face.cells[cell].quarters.iter().enumerate() {
            if let Some(cell_box) = &quarter.cell_box {
                if cell_box.entry_before(origin, dir, limit).is_none() {
                    continue;
                }
            }
            let region = region.quarter(q);
            let (root, n) =
                self.newton(face, region, quarter.centre, origin, dir, Aim::Ray, values);
            steps += n;
            if let Some(root) = root {
                keep(root);
            }
        }
        steps
    }

    /// Newton from the centre of `region` (where the face is `centre`), kept
    /// inside the widened region: the root it converges to, if any, and the
    /// steps it took.
    #[allow(clippy::too_many_arguments)]
    fn newton(
        &self,
        face: &FaceTape,
        region: Region,
        centre: FaceEval,
        origin: V3,
        dir: V3,
        aim: Aim,
        values: &mut Vec<f64>,
    ) -> (Option<Root>, u32) {
        let tolerance = CONVERGENCE * self.bounds.radius;
        let (lo, hi) = region.widened();
        let (mut ab, mut e) = (region.centre(), centre);
        let (mut t, third) = match aim {
            Aim::Ray => (dot(sub(e.point, origin), dir), dir.map(|c| -c)),
            Aim::Plane { t, normal } => (t, normal),
        };
        let mut outward = 0;
        let mut steps = 0;
        while steps < self.search.max_steps {
            steps += 1;
            let Some(step) = solve3(e.d_a, e.d_b, third, sub(e.point, ray_at(origin, dir, t)))
            else {
                break;
            };
            let wanted = [0, 1].map(|k| ab[k] - step[k]);
            ab = [0, 1].map(|k| wanted[k].clamp(lo[k], hi[k]));
            outward = if wanted == ab { 0 } else { outward + 1 };
            if outward >= self.search.patience {
                break;
            }
            if aim == Aim::Ray {
                t -= step[2];
            }
            e = face.eval(ab[0], ab[1], values);
            let gap = sub(e.point, ray_at(origin, dir, t));
            if dot(gap, gap) < tolerance * tolerance {
                let normal = cross(e.d_a, e.d_b);
                return (Some(Root { ab, t, normal }), steps);
            }
        }
        (None, steps)
    }

    /// The nearest hit on the part of the solid where `plane.side(p) <= 0`,
    /// or on its cut face: as `trace_section` in the shader.
    fn trace_cut(&self, origin: V3, dir: V3, plane: &Plane, scratch: &mut Scratch) -> Hit {
        let side = plane.side(origin);
        let rate = dot(plane.normal, dir);
        let t_plane = -side / rate;
        if side > 0.0 {
            if rate >= 0.0 {
                return Hit::MISS;
            }
            let mut cut = Hit::MISS;
            self.cut_face(&mut cut, plane, origin, dir, t_plane, scratch);
            if cut.face == Some(SECTION_FACE) {
                return cut;
            }
            let mut hit = self.trace_between(origin, dir, t_plane, 1e30, scratch);
            hit.iterations += cut.iterations;
            hit.solves += cut.solves;
            return hit;
        }
        let t_leave = if rate > 0.0 { t_plane } else { 1e30 };
        let mut hit = self.trace_between(origin, dir, 0.0, t_leave, scratch);
        if hit.face.is_none() && rate > 0.0 {
            self.cut_face(&mut hit, plane, origin, dir, t_plane, scratch);
        }
        hit
    }

    /// The cut face at t, when the solid holds the point there.
    fn cut_face(
        &self,
        best: &mut Hit,
        plane: &Plane,
        origin: V3,
        dir: V3,
        t: f64,
        scratch: &mut Scratch,
    ) {
        let (found, steps) = self.interior_params(ray_at(origin, dir, t), &mut scratch.values);
        best.iterations += steps;
        best.solves += 1;
        if let Some(params) = found {
            let n = plane.normal;
            best.t = t;
            best.face = Some(SECTION_FACE);
            best.normal = if dot(n, dir) > 0.0 { n.map(|c| -c) } else { n };
            best.params = params;
        }
    }

    /// The parameters (scaled to [0, 1]) of a point of the solid at `p`, and
    /// the Newton steps taken: as `solid_params` in the shader.
    fn interior_params(&self, p: V3, scratch: &mut Vec<f64>) -> (Option<V3>, u32) {
        let lo = self.ranges.map(|r| r.lo);
        let hi = self.ranges.map(|r| r.hi);
        let n = self.interior_cells.map(|c| c as usize);
        let size = [0, 1, 2].map(|k| (hi[k] - lo[k]) / n[k] as f64);
        let tolerance = CONVERGENCE * self.bounds.radius;
        let mut out = [0.0; 12];
        let mut eval = |x: V3, scratch: &mut Vec<f64>| {
            self.interior.eval_into(x, scratch, &mut out);
            let column = |k: usize| [out[3 * k], out[3 * k + 1], out[3 * k + 2]];
            [column(0), column(1), column(2), column(3)]
        };
        let mut steps = 0;
        for c in 0..n[0] * n[1] * n[2] {
            let cell = [c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])].map(|i| i as f64);
            let cell_lo = [0, 1, 2].map(|k| lo[k] + (cell[k] - CELL_MARGIN) * size[k]);
            let cell_hi = [0, 1, 2].map(|k| lo[k] + (cell[k] + 1.0 + CELL_MARGIN) * size[k]);
            let mut x = [0, 1, 2].map(|k| lo[k] + (cell[k] + 0.5) * size[k]);
            let [mut point, mut d_u, mut d_v, mut d_w] = eval(x, scratch);
            let reach =
                CELL_REACH * (norm(d_u) * size[0] + norm(d_v) * size[1] + norm(d_w) * size[2]);
            let miss = norm(sub(point, p));
            if miss.is_nan() || miss > reach {
                continue;
            }
            for _ in 0..self.search.max_steps {
                steps += 1;
                let Some(step) = solve3(d_u, d_v, d_w, sub(point, p)) else {
                    break;
                };
                x = [0, 1, 2].map(|k| (x[k] - step[k]).clamp(cell_lo[k], cell_hi[k]));
                [point, d_u, d_v, d_w] = eval(x, scratch);
                if norm(sub(point, p)) < tolerance {
                    let within = (0..3).all(|k| {
                        let slack = EDGE_TOLERANCE * (hi[k] - lo[k]);
                        x[k] >= lo[k] - slack && x[k] <= hi[k] + slack
                    });
                    if within {
                        let scaled =
                            [0, 1, 2].map(|k| ((x[k] - lo[k]) / (hi[k] - lo[k])).clamp(0.0, 1.0));
                        return (Some(scaled), steps);
                    }
                    break;
                }
            }
        }
        (None, steps)
    }

    /// The bounding sphere the renderer clips rays to.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }
}

/// A Newton cell's (or quarter's) part of the parameter box: its corner
/// and size.
#[derive(Clone, Copy)]
struct Region {
    lo: [f64; 2],
    size: [f64; 2],
}

impl Region {
    fn centre(&self) -> [f64; 2] {
        [0, 1].map(|k| self.lo[k] + 0.5 * self.size[k])
    }

    /// Quarter `q` (lo lo, hi lo, lo hi, hi hi).
    fn quarter(&self, q: usize) -> Region {
        let size = self.size.map(|s| 0.5 * s);
        let corner = [q % 2, q / 2];
        let lo = [0, 1].map(|k| self.lo[k] + corner[k] as f64 * size[k]);
        Region { lo, size }
    }

    /// The region widened by the cell margin on every side, where Newton
    /// stays.
    fn widened(&self) -> ([f64; 2], [f64; 2]) {
        (
            [0, 1].map(|k| self.lo[k] - CELL_MARGIN * self.size[k]),
            [0, 1].map(|k| self.lo[k] + (1.0 + CELL_MARGIN) * self.size[k]),
        )
    }
}

/// Cell `cell` of the face's grid (row by row along a).
fn cell_region(face: &FaceTape, fbox: FaceBox, cell: usize) -> Region {
    let grid = face.grid;
    let size = [0, 1].map(|k| (fbox.hi[k] - fbox.lo[k]) / grid[k] as f64);
    let corner = [cell as u32 % grid[0], cell as u32 / grid[0]];
    let lo = [0, 1].map(|k| fbox.lo[k] + corner[k] as f64 * size[k]);
    Region { lo, size }
}

/// Whether a face whose normal is `n` is within `GRAZING` of edge-on to the
/// ray. A normal that is not a number (the face undefined or singular
/// there) counts as edge-on: a cell's quarters are searched when its centre
/// is no start.
fn edge_on(n: V3, dir: V3) -> bool {
    let c = dot(n, dir);
    let (square, limit) = (c * c, GRAZING * GRAZING * dot(n, n));
    square < limit || square.is_nan() || limit.is_nan()
}

/// Where the ray enters and leaves a sphere.
fn sphere_span(origin: V3, dir: V3, sphere: &Bounds) -> Option<(f64, f64)> {
    let oc = sub(origin, sphere.center);
    let b = dot(oc, dir);
    let c = dot(oc, oc) - sphere.radius * sphere.radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    Some(((-b - s).max(0.0), -b + s))
}

/// Whether the ray meets the sphere and enters it (or starts inside) before
/// `limit` > 0: as `sphere_span`, without its square root.
fn enters_before(origin: V3, dir: V3, sphere: &Bounds, limit: f64) -> bool {
    let oc = sub(origin, sphere.center);
    let b = dot(oc, dir);
    let disc = b * b - (dot(oc, oc) - sphere.radius * sphere.radius);
    // Enters at -b - √disc: before the limit when √disc > -b - limit.
    let margin = -b - limit;
    disc >= 0.0 && (margin < 0.0 || disc > margin * margin)
}

/// Cramer's rule on [c0, c1, c2] x = f, as `solve3` in the shader; None when
/// singular.
fn solve3(c0: V3, c1: V3, c2: V3, f: V3) -> Option<V3> {
    let c12 = cross(c1, c2);
    let det = dot(c0, c12);
    if det.abs() < SINGULAR || det.is_nan() {
        return None;
    }
    let x = [dot(f, c12), dot(c0, cross(f, c2)), dot(c0, cross(c1, f))].map(|v| v / det);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// A convex polygon face (`FaceKind::Plane`), as `polygon_hit` in the
/// shader: its plane n · x = d, and each edge moved out to where the
/// parameter across it exceeds its range by the edge tolerance, as the
/// direction into the face and that direction's dot product with a point on
/// the edge (both zero for a collapsed edge, an apex: moved out, it would
/// turn round, so every point is inside it).
#[derive(Clone, Copy)]
struct Polygon {
    normal: V3,
    offset: f64,
    edges: [(V3, f64); 4],
}

impl Polygon {
    /// From M at the corners of a bilinear face (lo lo, hi lo, lo hi, hi hi).
    fn new(corners: [V3; 4], radius: f64) -> Polygon {
        let [p00, p10, p01, p11] = corners;
        let at = |s: f64, r: f64| {
            [0, 1, 2].map(|k| {
                p00[k]
                    + s * (p10[k] - p00[k])
                    + r * (p01[k] - p00[k])
                    + s * r * (p11[k] - p10[k] - p01[k] + p00[k])
            })
        };
        let (lo, hi) = (-EDGE_TOLERANCE, 1.0 + EDGE_TOLERANCE);
        let normal = cross(sub(p11, p00), sub(p01, p10));
        // In winding order: each edge, and its line moved out.
        let edges = [
            (sub(p10, p00), at(0.0, lo), at(1.0, lo)),
            (sub(p11, p10), at(hi, 0.0), at(hi, 1.0)),
            (sub(p01, p11), at(1.0, hi), at(0.0, hi)),
            (sub(p00, p01), at(lo, 1.0), at(lo, 0.0)),
        ]
        .map(|(edge, p, q)| {
            let inward = match norm(edge) <= 1e-6 * radius {
                true => [0.0; 3],
                false => cross(normal, sub(q, p)),
            };
            (inward, dot(inward, p))
        });
        Polygon {
            normal,
            offset: dot(normal, p00),
            edges,
        }
    }

    /// t where the ray meets the plane, when that point is on the face.
    fn hit(&self, origin: V3, dir: V3) -> Option<f64> {
        let t = (self.offset - dot(self.normal, origin)) / dot(self.normal, dir);
        let x = ray_at(origin, dir, t);
        let inside = self
            .edges
            .iter()
            .all(|&(inward, offset)| dot(x, inward) >= offset);
        (inside && t.is_finite()).then_some(t)
    }
}

/// Samples per parameter of a Newton cell for its box.
const BOX_SAMPLES: usize = 7;
/// Each side of a cell's box moves out by this fraction of its largest
/// extent besides its bulges, for rounding.
const BOX_ROUNDING: f64 = 1e-3;

/// A Newton cell's points in a frame at its centre: along ∂M/∂a, along the
/// normal, and across both, with the range each coordinate takes (sampled,
/// and widened by the margin). A ray that misses it misses the cell.
#[derive(Clone, Copy)]
struct CellBox {
    centre: V3,
    axes: [V3; 3],
    lo: V3,
    hi: V3,
}

impl CellBox {
    /// The box of a cell's `points`, an n × n grid over it (row by row
    /// along a), in the frame at its `centre`.
    fn around(centre: &FaceEval, points: &[V3], n: usize) -> Option<CellBox> {
        let along = normalize(centre.d_a);
        let normal = normalize(cross(centre.d_a, centre.d_b));
        let axes = [along, normal, cross(normal, along)];
        if axes.iter().flatten().any(|c| !c.is_finite()) {
            return None;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &p in points {
            let gap = sub(p, centre.point);
            for k in 0..3 {
                let x = dot(axes[k], gap);
                lo[k] = lo[k].min(x);
                hi[k] = hi[k].max(x);
            }
        }
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        if !extent.is_finite() {
            return None;
        }
        // Between the samples the cell departs from the bilinear
        // interpolation of the nearest four (which the box holds, being
        // convex) by about an eighth of the second differences along a and
        // b: the box moves out by eight times that, and by a sliver of its
        // extent for rounding.
        let mut bend = [0.0f64; 2];
        for j in 0..n {
            for i in 1..n - 1 {
                let at = |k: usize, along_a: bool| match along_a {
                    true => points[j * n + k],
                    false => points[k * n + j],
                };
                for (axis, along_a) in [true, false].into_iter().enumerate() {
                    let [p, q, r] = [i - 1, i, i + 1].map(|k| at(k, along_a));
                    let second = [0, 1, 2].map(|k| p[k] - 2.0 * q[k] + r[k]);
                    bend[axis] = bend[axis].max(norm(second));
                }
            }
        }
        let pad = bend[0] + bend[1] + BOX_ROUNDING * extent;
        Some(CellBox {
            centre: centre.point,
            axes,
            lo: lo.map(|x| x - pad),
            hi: hi.map(|x| x + pad),
        })
    }

    /// Where the ray enters the box, if it meets it and enters before
    /// `limit`.
    fn entry_before(&self, origin: V3, dir: V3, limit: f64) -> Option<f64> {
        let gap = sub(origin, self.centre);
        let (mut enter, mut leave) = (f64::NEG_INFINITY, f64::INFINITY);
        for k in 0..3 {
            let (o, d) = (dot(self.axes[k], gap), dot(self.axes[k], dir));
            let inv = 1.0 / d;
            let (t0, t1) = ((self.lo[k] - o) * inv, (self.hi[k] - o) * inv);
            enter = enter.max(t0.min(t1));
            leave = leave.min(t0.max(t1));
        }
        (enter <= leave && enter < limit).then_some(enter)
    }

    /// Whether the point is in the box.
    fn holds(&self, x: V3) -> bool {
        let gap = sub(x, self.centre);
        (0..3).all(|k| {
            let c = dot(self.axes[k], gap);
            c >= self.lo[k] && c <= self.hi[k]
        })
    }
}

/// Two unit directions across the ray, for projecting bilinear patches.
fn across(dir: V3) -> [V3; 2] {
    let helper = if dir[0].abs() > 0.7 {
        [0.0, 1.0, 0.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let e1 = normalize(cross(dir, helper));
    [e1, cross(dir, e1)]
}

fn ray_at(origin: V3, dir: V3, t: f64) -> V3 {
    [0, 1, 2].map(|k| origin[k] + dir[k] * t)
}

/// `n` (∂M/∂a × ∂M/∂b, or a plane's normal) as a unit normal turned towards the viewer (the viewer's direction
/// where it has none: an apex, a collapsed edge).
fn facing_normal(n: V3, dir: V3) -> V3 {
    let len = norm(n);
    if len.is_nan() || len <= 1e-12 {
        return dir.map(|c| -c);
    }
    let inverse = 1.0 / len;
    let n = n.map(|c| c * inverse);
    if dot(n, dir) > 0.0 {
        n.map(|c| -c)
    } else {
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell's box, built from `BOX_SAMPLES` points a side, and every
    /// quarter's, holds the points of its region sampled four times as
    /// densely: the margin covers what bulges between the samples, on every
    /// example.
    #[test]
    fn cell_boxes_hold_their_cells() {
        let dense = 4 * (BOX_SAMPLES - 1) + 1;
        let mut checked = 0;
        let examples = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/examples"));
        for path in examples.unwrap().map(|entry| entry.unwrap().path()) {
            if path.extension().is_none_or(|e| e != "tpps") {
                continue;
            }
            let source = std::fs::read_to_string(&path).unwrap();
            let compiled = crate::compile_with(&source, crate::Method::Exact).unwrap();
            let renderer = CpuRenderer::new(&compiled.solid);
            let mut scratch = Vec::new();
            for face in &renderer.faces {
                let fbox = renderer.face_box(face);
                for (index, cell) in face.cells.iter().enumerate() {
                    let region = cell_region(face, fbox, index);
                    let quarters = cell.quarters.iter().enumerate();
                    let regions =
                        quarters.map(|(q, quarter)| (region.quarter(q), quarter.cell_box));
                    for (region, cell_box) in regions.chain([(region, cell.cell_box)]) {
                        let Some(cell_box) = cell_box else { continue };
                        for s in 0..dense * dense {
                            let x = [s % dense, s / dense].map(|i| i as f64 / (dense - 1) as f64);
                            let [a, b] = [0, 1].map(|k| region.lo[k] + x[k] * region.size[k]);
                            let point = face.point(a, b, &mut scratch);
                            assert!(
                                cell_box.holds(point),
                                "{}: face {:?}, cell {index}: M({a}, {b}) outside its box",
                                path.display(),
                                face.id,
                            );
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 500, "only {checked} cells and quarters had boxes");
    }
}
