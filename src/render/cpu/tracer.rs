//! One ray through the CPU renderer's tables: the closed forms and the fold
//! search of the shader's `trace_between`, step for step, and every other
//! surface by the certified search (`crate::search`), its f64 oracle.

use super::closed::bilinear_roots;
use super::tables::FaceBox;
use super::CpuRenderer;
use crate::folds::ParamBox;
use crate::geom::{across, solve3, DMat3, DVec2, DVec3, Ray};
use crate::plan::fold::{Fold, FoldPoint};
use crate::plan::FaceKind;
use crate::render::shading::{Hit, FOLD_FACE};
use crate::search::{self, Root};
use crate::solid::Range;
use crate::tuning::exact_method::{
    CELL_MARGIN, CONVERGENCE, EDGE_TOLERANCE, GRAZING, NUDGE, SINGULAR_NORMAL,
};

/// One thread's working memory for its rays.
#[derive(Default)]
pub(super) struct Scratch {
    values: Vec<f64>,
    candidates: Vec<Candidate>,
    search: search::Scratch,
}

impl Scratch {
    /// Working memory for tape evaluations.
    pub fn values(&mut self) -> &mut Vec<f64> {
        &mut self.values
    }
}

/// What a ray may meet, from t = `along` on (where it enters the bounds of
/// a surface's enclosure tree, or a fold cell's sphere), which orders the
/// search.
struct Candidate {
    along: f64,
    target: Target,
}

/// A surface searched over its enclosure tree, or a cell of the fold.
#[derive(Clone, Copy)]
enum Target {
    Surface(usize),
    Fold { cell: usize },
}

/// A ray being traced: the nearest hit so far and the work done.
pub(super) struct Tracer<'a> {
    renderer: &'a CpuRenderer,
    ray: Ray,
    /// Hits before this t do not count.
    t_near: f64,
    best: Hit,
    steps: u32,
    solves: u32,
    values: &'a mut Vec<f64>,
}

impl<'a> Tracer<'a> {
    /// The nearest hit with t in [t_lo, t_hi): as `trace_between` in the
    /// shader, with the curved and flat faces found by the certified search.
    pub fn trace_between(
        renderer: &'a CpuRenderer,
        ray: &Ray,
        (t_lo, t_hi): (f64, f64),
        scratch: &'a mut Scratch,
    ) -> Hit {
        // The solid's bounding sphere, as the shader's: where the picture
        // is framed and the depth range is set.
        let Some((enter, leave)) = renderer.bounds.sphere().span(ray) else {
            return Hit::MISS;
        };
        let t_near = enter.max(t_lo);
        if t_near > leave || t_near >= t_hi {
            return Hit::MISS;
        }
        let Scratch {
            values,
            candidates,
            search,
        } = scratch;
        let mut tracer = Tracer {
            renderer,
            ray: *ray,
            t_near,
            best: Hit {
                t: t_hi,
                ..Hit::MISS
            },
            steps: 0,
            solves: 0,
            values,
        };
        tracer.gather(candidates);
        tracer.search(candidates, search);
        Hit {
            iterations: tracer.steps,
            solves: tracer.solves,
            ..tracer.best
        }
    }

    /// Tries the closed forms, and gathers the surfaces whose enclosure
    /// the ray enters and the fold's cells whose sphere it passes through.
    fn gather(&mut self, candidates: &mut Vec<Candidate>) {
        let ray = self.ray;
        // Found at the first bilinear face, if any.
        let mut across_ray = None;
        candidates.clear();
        for &index in &self.renderer.order {
            let table = &self.renderer.surfaces[index];
            let fbox = table.face_box();
            match self.renderer.kind(table) {
                // Not boundary, or no area: never hit (as in the shader).
                FaceKind::Seam | FaceKind::Degenerate => {}
                FaceKind::Plane => {
                    let polygon = table
                        .polygon
                        .as_ref()
                        .expect("a plane face has its polygon");
                    match polygon.hit(&ray) {
                        Some(t) if t >= self.t_near && t < self.best.t => {
                            self.take(index, t, polygon.normal);
                        }
                        _ => {}
                    }
                    self.count(1, 1);
                }
                FaceKind::Bilinear => {
                    let across = *across_ray.get_or_insert_with(|| across(ray.dir));
                    for root in bilinear_roots(table.surface.corners, fbox, &ray, across)
                        .into_iter()
                        .flatten()
                    {
                        self.consider(index, fbox, root);
                    }
                    self.count(1, 1);
                }
                FaceKind::Flat | FaceKind::Curved => {
                    let Some(bounds) = table.surface.tree.bounds() else {
                        continue;
                    };
                    match bounds.span(&ray) {
                        Some((enter, leave)) if enter < self.best.t && leave >= self.t_near => {
                            candidates.push(Candidate {
                                along: enter,
                                target: Target::Surface(index),
                            });
                        }
                        _ => {}
                    }
                }
            }
        }
        if let Some(fold) = &self.renderer.fold {
            for (cell, fold_cell) in fold.cells.iter().enumerate() {
                match fold_cell.sphere.span(&ray) {
                    Some((enter, leave)) if enter < self.best.t && leave >= self.t_near => {
                        candidates.push(Candidate {
                            along: enter,
                            target: Target::Fold { cell },
                        });
                    }
                    _ => {}
                }
            }
            self.solves += fold.cells.len() as u32;
        }
    }

    /// Searches the gathered candidates nearest first, so that a root
    /// found early culls what lies behind it on every surface.
    fn search(&mut self, candidates: &mut [Candidate], scratch: &mut search::Scratch) {
        candidates.sort_unstable_by(|p, q| p.along.total_cmp(&q.along));
        for candidate in candidates.iter() {
            if candidate.along >= self.best.t {
                break;
            }
            match candidate.target {
                Target::Surface(index) => self.surface_root(index, scratch),
                Target::Fold { cell } => self.fold_roots(cell),
            }
        }
    }

    /// The certified search of surface `index` for a root nearer than the
    /// best.
    fn surface_root(&mut self, index: usize, scratch: &mut search::Scratch) {
        let table = &self.renderer.surfaces[index];
        let mut work = search::Work::default();
        let span = (self.t_near, self.best.t);
        let root = search::nearest(&table.surface, &self.ray, span, scratch, &mut work);
        self.count(work.steps, work.boxes);
        if let Some(root) = root {
            self.consider(index, table.face_box(), root);
        }
    }

    /// Adds to the Newton steps and the solves.
    fn count(&mut self, steps: u32, solves: u32) {
        self.steps += steps;
        self.solves += solves;
    }

    /// Makes the point at `t` on surface `index`, with normal `n`, the best
    /// hit.
    fn take(&mut self, index: usize, t: f64, n: DVec3) {
        self.best.t = t;
        self.best.face = Some(index);
        self.best.normal = facing_normal(n, self.ray.dir);
    }

    /// Keeps `root` when it is on the face, in front and nearer than the best.
    fn consider(&mut self, index: usize, fbox: FaceBox, root: Root) {
        if fbox.holds(root.ab) && root.t >= self.t_near && root.t < self.best.t {
            let normal = self.limit_normal(index, fbox, &root);
            self.take(index, root.t, normal);
        }
    }

    /// The root's normal; at a singular point of the parametrisation (a
    /// pole, an apex: the normal vanishes) the normal `NUDGE` of the way to
    /// the face's centre, the limit of those around it (as the shader's
    /// `take`).
    fn limit_normal(&mut self, index: usize, fbox: FaceBox, root: &Root) -> DVec3 {
        let radius = self.renderer.bounds.radius;
        let area = (fbox.hi - fbox.lo).element_product();
        if root.normal.length() * area >= SINGULAR_NORMAL * radius * radius {
            return root.normal;
        }
        let ab = root.ab.lerp(fbox.lerp(DVec2::splat(0.5)), NUDGE);
        let e = self.renderer.surfaces[index]
            .surface
            .eval(ab.x, ab.y, self.values);
        e.d_a.cross(e.d_b)
    }

    /// Newton on the fold in one cell, from its centre; and again in each of
    /// its eighths when the ray meets the fold nearly edge-on (at the
    /// centre, J's near-null direction, or at the root), as `cell_roots`
    /// does with a face's quarters.
    fn fold_roots(&mut self, cell: usize) {
        let renderer = self.renderer;
        let fold = renderer.fold.as_ref().expect("a fold cell has its fold");
        let region = fold.cells[cell].params;
        let centre = fold.eval(region.centre(), self.values);
        let root = self.fold_newton(fold, region, centre);
        let again = edge_on(centre.normal(), self.ray.dir)
            || root.is_some_and(|root| edge_on(root.normal, self.ray.dir));
        if let Some(root) = root {
            self.consider_fold(root);
        }
        if !again {
            return;
        }
        for eighth in region.eighths() {
            let centre = fold.eval(eighth.centre(), self.values);
            if let Some(root) = self.fold_newton(fold, eighth, centre) {
                self.consider_fold(root);
            }
        }
    }

    /// Keeps a fold root when it is in the parameter box, in front and
    /// nearer than the best.
    fn consider_fold(&mut self, root: FoldRoot) {
        let slack = |r: Range| EDGE_TOLERANCE * r.width();
        let inside = (0..3).all(|k| {
            let r = self.renderer.ranges[k];
            root.at[k] >= r.lo - slack(r) && root.at[k] <= r.hi + slack(r)
        });
        if inside && root.t >= self.t_near && root.t < self.best.t {
            self.take(FOLD_FACE, root.t, root.normal);
        }
    }

    /// Newton on M(x) = E + t d, det J(x) = 0 from the centre of `region`
    /// (where the fold is `centre`), kept inside the widened region: t is
    /// eliminated (the ray as two planes across it, t the point's distance
    /// along it), leaving three equations in u, v, w, the det J row scaled
    /// to the others' length ([`FoldPoint::rows`]). Converged when M is
    /// within the tolerance of the ray and det J within `CONVERGENCE` of
    /// its change across the parameter box from 0 (as the shader's
    /// `fold_newton`).
    fn fold_newton(
        &mut self,
        fold: &Fold,
        region: ParamBox,
        centre: FoldPoint,
    ) -> Option<FoldRoot> {
        let ray = self.ray;
        let search = &self.renderer.search;
        let tolerance = CONVERGENCE * self.renderer.bounds.radius;
        let across = across(ray.dir);
        let size = DVec3::from(region.0.map(|r| r.width()));
        let widths = DVec3::from(self.renderer.ranges.map(|r| r.width()));
        let lo = DVec3::from(region.0.map(|r| r.lo)) - CELL_MARGIN * size;
        let hi = DVec3::from(region.0.map(|r| r.hi)) + CELL_MARGIN * size;
        let (mut x, mut e) = (DVec3::from(region.centre()), centre);
        let mut outward = 0;
        for _ in 0..search.max_steps {
            self.steps += 1;
            let gap = e.point - ray.origin;
            let (rows, det) = e.rows(across);
            let rhs = DVec3::new(across[0].dot(gap), across[1].dot(gap), det);
            let columns = DMat3::from_cols(rows[0], rows[1], rows[2]).transpose();
            let step = solve3([columns.x_axis, columns.y_axis, columns.z_axis], rhs)?;
            let wanted = x - step;
            x = wanted.clamp(lo, hi);
            outward = if wanted == x { 0 } else { outward + 1 };
            if outward >= search.patience {
                return None;
            }
            e = fold.eval(x.to_array(), self.values);
            let t = (e.point - ray.origin).dot(ray.dir);
            let miss = (e.point - ray.at(t)).length_squared();
            if miss < tolerance * tolerance
                && e.det.abs() <= CONVERGENCE * e.gradient.abs().dot(widths)
            {
                let normal = e.normal();
                return Some(FoldRoot {
                    at: x.to_array(),
                    t,
                    normal,
                });
            }
        }
        None
    }
}

/// A point where the ray meets the fold: its parameters, t and the fold's
/// normal there (unnormalised).
#[derive(Clone, Copy)]
struct FoldRoot {
    at: [f64; 3],
    t: f64,
    normal: DVec3,
}

/// Whether a face whose normal is `n` is within `GRAZING` of edge-on to the
/// ray. A normal that is not a number (the face undefined or singular
/// there) counts as edge-on: a cell's quarters are searched when its centre
/// is no start.
fn edge_on(n: DVec3, dir: DVec3) -> bool {
    let c = n.dot(dir);
    let (square, limit) = (c * c, GRAZING * GRAZING * n.length_squared());
    square < limit || square.is_nan() || limit.is_nan()
}

/// `n` (∂M/∂a × ∂M/∂b, or a plane's normal) as a unit normal turned
/// towards the viewer (the viewer's direction where it has none: an apex,
/// a collapsed edge).
pub(super) fn facing_normal(n: DVec3, dir: DVec3) -> DVec3 {
    let len = n.length();
    if len.is_nan() || len <= 1e-12 {
        return -dir;
    }
    let n = n * (1.0 / len);
    if n.dot(dir) > 0.0 {
        -n
    } else {
        n
    }
}
