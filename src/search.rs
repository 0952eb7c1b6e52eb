//! The certified ray–surface search, in f64: where a ray meets a boundary
//! surface, found over the surface's enclosure tree (`plan::enclosure`), so
//! that no root is missed and each is unique where it is proven. The CPU
//! renderer, `intersect` and `measure` all find their roots here; it is the
//! oracle of the shaders' f32 searches.
//!
//! The ray is written as two planes across it, so a root is a zero of
//! G(a, b) = (p₁·(M(a, b) − o), p₂·(M(a, b) − o)), two equations in the two
//! free parameters, and t = d·(M − o). Boxes are visited nearest bounds
//! first; in each, the Krawczyk operator
//! K = m − Y·G(m) + (I − Y·J_G(box))·(box − m), Y = J_G(m)⁻¹ at the middle,
//! J_G(box) from the box's interval partials, decides:
//! - K outside the box (or G's mean-value bounds away from 0): **no root**
//!   in the box, for sure (every root x satisfies x ∈ K);
//! - K strictly inside: **exactly one root**, and the simplified Newton map
//!   x − Y·G(x) sends the box into K, so Newton kept in the box reaches it
//!   (Krawczyk 1969, Moore 1977);
//! - else, where J_G's interval determinant leaves out 0, **at most one
//!   root** (G is one-to-one on the box: G(x) − G(x') is a matrix of
//!   J_G(box) times x − x'): Newton from the middle, and the root it
//!   reaches is the box's only one; where it reaches none in a few steps
//!   the box is undecided;
//! - otherwise the box is halved and each half tried again, with its own
//!   interval partials, down to `RAY_LEVELS` halvings below the tree's
//!   floor and `MAX_BOXES` halvings in all. A box there that is neither
//!   excluded nor proven (a ray grazing the surface at a silhouette, a
//!   singular point, a curve where M stops being defined) is solved by
//!   Newton from its middle, and the root it gives, if any, is marked not
//!   certain.
//!
//! So a root is missed only inside such a box; every box's bounds are
//! inclusions, so no box that holds a root is ever culled.

use crate::expr::interval::Interval;
use crate::geom::{across, DVec2, DVec3, Ray};
use crate::plan::enclosure::{halves, span, Patch, MAX_LEVEL};
use crate::plan::Surface;
use crate::solid::Range;
use crate::tuning::exact_method::{EDGE_TOLERANCE, UNIQUE_STEPS};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Halvings a ray's own subdivision goes below the tree's floor, at most.
pub const RAY_LEVELS: u32 = 8;
/// Undecided boxes one search halves, at most: past it (a ray along a
/// curve where M is undefined, or along a collapsed edge) the rest are
/// solved by Newton from their middles, and their roots are not certain.
pub const MAX_BOXES: u32 = 2_000;
/// Newton steps in a box, at most (a proven root is reached in a few; a
/// floor box's Newton may not converge).
const MAX_STEPS: u32 = 40;

/// Where a ray meets a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    /// The free parameters (a, b) there.
    pub ab: DVec2,
    /// The distance along the ray.
    pub t: f64,
    /// ∂M/∂a × ∂M/∂b there (unnormalised; zero at a singular point).
    pub normal: DVec3,
    /// Proven unique in its box and reached by Newton (false: found in a
    /// floor box that could not be decided).
    pub certain: bool,
}

/// What a search did, for the heat maps and the benches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    /// Boxes tested.
    pub boxes: u32,
    /// Newton steps.
    pub steps: u32,
}

/// One thread's working memory for its searches.
#[derive(Default)]
pub struct Scratch {
    values: Vec<f64>,
    intervals: Vec<Interval>,
    queue: BinaryHeap<Pending>,
    split: Vec<RayBox>,
}

/// A box waiting to be searched, ordered by where the ray enters its bounds.
struct Pending {
    enter: f64,
    piece: Piece,
}

/// A node of the tree, or a box the ray's own subdivision made (an index
/// into `Scratch::split`).
#[derive(Clone, Copy)]
enum Piece {
    Node(u32),
    Split(u32),
}

/// A box of one ray's subdivision: its part of the face, how often it was
/// halved along a and b, and the surface's bounds over it.
#[derive(Clone, Copy)]
struct RayBox {
    ab: [Range; 2],
    levels: [u32; 2],
    patch: Patch,
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.enter == other.enter
    }
}
impl Eq for Pending {}
impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Pending {
    /// The heap is a max-heap: the nearest box is the greatest.
    fn cmp(&self, other: &Self) -> Ordering {
        other.enter.total_cmp(&self.enter)
    }
}

/// Which roots a search wants.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Want {
    /// The nearest: each root found culls the boxes beyond it.
    Nearest,
    /// Every one.
    All,
}

/// The nearest root of `surface` on `ray` with t in [t_lo, t_hi), if any.
pub fn nearest(
    surface: &Surface,
    ray: &Ray,
    span: (f64, f64),
    scratch: &mut Scratch,
    work: &mut Work,
) -> Option<Root> {
    let mut best = None;
    search(surface, ray, span, Want::Nearest, scratch, work, |root| {
        best = Some(root)
    });
    best
}

/// Every root of `surface` on `ray` with t in [t_lo, t_hi), nearest first.
/// Boxes overlap (`plan::enclosure::INFLATION`), so one root may be found
/// in two: those within 1e-7 of the face's width of one another are one.
pub fn roots(surface: &Surface, ray: &Ray, span: (f64, f64), scratch: &mut Scratch) -> Vec<Root> {
    let mut found: Vec<Root> = Vec::new();
    let widths = DVec2::new(surface.map.ranges[0].width(), surface.map.ranges[1].width());
    search(
        surface,
        ray,
        span,
        Want::All,
        scratch,
        &mut Work::default(),
        |root| {
            let same = |r: &Root| ((r.ab - root.ab) / widths).abs().max_element() < 1e-7;
            match found.iter_mut().find(|r| same(r)) {
                // A proven root replaces an unproven one at the same place.
                Some(r) => r.certain |= root.certain,
                None => found.push(root),
            }
        },
    );
    found.sort_by(|p, q| p.t.total_cmp(&q.t));
    found
}

/// The search over the tree: boxes nearest first, each excluded, solved or
/// halved; `found` is called with each root on the face in the span.
fn search(
    surface: &Surface,
    ray: &Ray,
    (t_lo, mut t_hi): (f64, f64),
    want: Want,
    scratch: &mut Scratch,
    work: &mut Work,
    mut found: impl FnMut(Root),
) {
    let tree = &surface.tree;
    if tree.nodes.is_empty() {
        return;
    }
    let face = surface.map.ranges;
    let planes = across(ray.dir);
    let Scratch {
        values,
        intervals,
        queue,
        split,
    } = scratch;
    queue.clear();
    split.clear();
    let mut popped = 0;
    let entered = |bounds: &[Interval; 3], t_hi: f64| {
        span(bounds, ray)
            .filter(|&(enter, leave)| leave >= t_lo && enter < t_hi)
            .map(|(enter, _)| enter)
    };
    if let Some(enter) = entered(&tree.nodes[0].hull, t_hi) {
        queue.push(Pending {
            enter,
            piece: Piece::Node(0),
        });
    }
    while let Some(Pending { enter, piece }) = queue.pop() {
        if enter >= t_hi {
            break;
        }
        work.boxes += 1;
        let (ab, levels, patch) = match piece {
            Piece::Node(index) => {
                let node = &tree.nodes[index as usize];
                if let Some(first) = node.children {
                    for child in [first, first + 1] {
                        if let Some(enter) = entered(&tree.nodes[child as usize].hull, t_hi) {
                            queue.push(Pending {
                                enter,
                                piece: Piece::Node(child),
                            });
                        }
                    }
                    continue;
                }
                (node.ab, node.levels, node.patch)
            }
            Piece::Split(index) => {
                let RayBox { ab, levels, patch } = split[index as usize];
                (ab, levels, patch)
            }
        };
        let verdict = krawczyk(&patch, ray, planes);
        let root = match verdict {
            Verdict::None => None,
            Verdict::One(y) => newton(surface, &patch, ray, planes, Seek::Proven(y), values, work)
                .map(|root| Root {
                    certain: true,
                    ..root
                }),
            Verdict::Unique | Verdict::Unknown => {
                let unique = matches!(verdict, Verdict::Unique)
                    .then(|| newton(surface, &patch, ray, planes, Seek::Unique, values, work))
                    .flatten();
                match unique {
                    // The box's only root.
                    Some(root) => Some(Root {
                        certain: true,
                        ..root
                    }),
                    None => {
                        popped += 1;
                        let halved = (popped <= MAX_BOXES)
                            .then(|| ray_halves(surface, ab, levels, &patch, intervals))
                            .flatten();
                        match halved {
                            // A certain leaf the ray meets too nearly edge-on, or
                            // an uncertain one: halved for this ray.
                            Some(halves) => {
                                for half in halves {
                                    if let Some(enter) = entered(&half.patch.bounds, t_hi) {
                                        queue.push(Pending {
                                            enter,
                                            piece: Piece::Split(split.len() as u32),
                                        });
                                        split.push(half);
                                    }
                                }
                                None
                            }
                            None => newton(surface, &patch, ray, planes, Seek::Floor, values, work),
                        }
                    }
                }
            }
        };
        let Some(root) = root else { continue };
        let on_face = (0..2).all(|k| {
            let r = face[k];
            let slack = EDGE_TOLERANCE * r.width();
            root.ab[k] >= r.lo - slack && root.ab[k] <= r.hi + slack
        });
        if on_face && root.t >= t_lo && root.t < t_hi {
            if want == Want::Nearest {
                t_hi = root.t;
            }
            found(root);
        }
    }
}

/// A box's halves for one ray's subdivision, each with its levels and
/// bounds; None at the floor (`RAY_LEVELS` below the tree's on both axes).
/// A sound box is halved along the axis its bounds stretch along; one
/// where M is unbounded or undefined in part along the axis that gives a
/// sound half (across a pole's line, not along it, where halving along it
/// would double the boxes at every level), else the less halved one.
fn ray_halves(
    surface: &Surface,
    ab: [Range; 2],
    levels: [u32; 2],
    patch: &Patch,
    scratch: &mut Vec<Interval>,
) -> Option<[RayBox; 2]> {
    let floor = MAX_LEVEL + RAY_LEVELS;
    let split = |axis: usize, scratch: &mut Vec<Interval>| {
        let mut levels = levels;
        levels[axis] += 1;
        halves(ab, axis).map(|half| RayBox {
            ab: half,
            levels,
            patch: Patch::over(surface, half, scratch),
        })
    };
    let open: Vec<usize> = [0, 1].into_iter().filter(|&k| levels[k] < floor).collect();
    if patch.is_sound() {
        let axis = patch.split_axis(surface.map.ranges);
        let axis = if open.contains(&axis) {
            axis
        } else {
            *open.first()?
        };
        return Some(split(axis, scratch));
    }
    let mut best: Option<(usize, u32, [RayBox; 2])> = None;
    for axis in open {
        let halves = split(axis, scratch);
        let sound = halves.iter().filter(|h| h.patch.is_sound()).count();
        let better = match &best {
            None => true,
            Some((best_sound, best_level, _)) => {
                sound > *best_sound || (sound == *best_sound && levels[axis] < *best_level)
            }
        };
        if better {
            best = Some((sound, levels[axis], halves));
        }
    }
    best.map(|(_, _, halves)| halves)
}

/// What the Krawczyk test says of a box.
#[derive(Debug)]
enum Verdict {
    /// No root in it.
    None,
    /// Exactly one, reached by Newton with `Y` (the inverse of J_G at the
    /// middle, row by row) kept in the box.
    One([[f64; 2]; 2]),
    /// At most one (G is one-to-one on the box), not proven to be reached:
    /// Newton from the middle, and where it does not converge, undecided.
    Unique,
    /// Undecided.
    Unknown,
}

/// The rounding allowance of the Krawczyk test's plain f64 arithmetic,
/// relative to the magnitudes it sums: each bound below is a handful of
/// products and sums (under 20 roundings of at most one ulp, 1.1e-16 each),
/// so this covers them with room to spare, and the test stays an inclusion
/// without an outward rounding at every step.
const F64_SLACK: f64 = 1e-14;

/// A bound as its middle and radius.
#[derive(Clone, Copy)]
struct MidRad {
    mid: f64,
    rad: f64,
}

/// p · x for an interval vector x, the rounding covered.
fn mid_rad_dot(p: DVec3, x: &[Interval; 3]) -> MidRad {
    let mid = DVec3::from(x.map(Interval::mid));
    let rad = DVec3::from(x.map(|i| 0.5 * (i.hi - i.lo)));
    let size = p.abs().dot(mid.abs() + rad);
    MidRad {
        mid: p.dot(mid),
        rad: p.abs().dot(rad) + F64_SLACK * size,
    }
}

/// The ray's system over the box: G at the middle, from M there as
/// intervals (its evaluation's rounding and the subtraction's covered),
/// and J_G's rows over the box.
fn system(patch: &Patch, ray: &Ray, planes: [DVec3; 2]) -> ([MidRad; 2], [[MidRad; 2]; 2]) {
    let gap = patch.point - ray.origin;
    let size = patch.point.abs() + ray.origin.abs();
    let g = planes.map(|p| MidRad {
        mid: p.dot(gap),
        rad: p.abs().dot(DVec3::splat(patch.point_error)) + F64_SLACK * p.abs().dot(size),
    });
    let j = planes.map(|p| patch.partials.each_ref().map(|d| mid_rad_dot(p, d)));
    (g, j)
}

/// The Krawczyk test of the ray's system over `patch`'s box, in mid-rad
/// form: with h the box's half-widths, Y the inverse of J_G's middle,
/// K − m = −Y·G(m) + (I − Y·J_G(box))·[−h, h], each row bounded by its
/// middle and radius.
fn krawczyk(patch: &Patch, ray: &Ray, planes: [DVec3; 2]) -> Verdict {
    if !patch.is_sound() {
        return Verdict::Unknown;
    }
    let (g, j) = system(patch, ray, planes);
    let h = patch.search.map(|r| 0.5 * r.width());
    // G over the box, by the mean value theorem: no zero, no root.
    for i in 0..2 {
        let reach = (0..2)
            .map(|k| (j[i][k].mid.abs() + j[i][k].rad) * h[k])
            .sum::<f64>();
        if g[i].mid.abs() - g[i].rad > reach * (1.0 + F64_SLACK) {
            return Verdict::None;
        }
    }
    // No matrix in J_G(box) singular (its interval determinant leaves out
    // 0): G is one-to-one on the box, for G(x) − G(x') is such a matrix
    // (the mean of J_G along the segment) times x − x'.
    let product = |p: MidRad, q: MidRad| p.mid.abs() * q.rad + p.rad * (q.mid.abs() + q.rad);
    let det = j[0][0].mid * j[1][1].mid - j[0][1].mid * j[1][0].mid;
    let det_rad = product(j[0][0], j[1][1])
        + product(j[0][1], j[1][0])
        + F64_SLACK
            * (j[0][0].mid * j[1][1].mid)
                .abs()
                .max((j[0][1].mid * j[1][0].mid).abs());
    let undecided = if det.abs() > det_rad {
        Verdict::Unique
    } else {
        Verdict::Unknown
    };
    let scale = j.iter().flatten().map(|x| x.mid.abs()).fold(0.0, f64::max);
    if det.is_nan() || det.abs() <= 1e-14 * scale * scale {
        return undecided;
    }
    let y = [
        [j[1][1].mid / det, -j[0][1].mid / det],
        [-j[1][0].mid / det, j[0][0].mid / det],
    ];
    let mut proven = true;
    for i in 0..2 {
        let centre = -(y[i][0] * g[0].mid + y[i][1] * g[1].mid);
        let mut rad = y[i][0].abs() * g[0].rad + y[i][1].abs() * g[1].rad;
        let mut size = y[i][0].abs() * g[0].mid.abs() + y[i][1].abs() * g[1].mid.abs();
        for k in 0..2 {
            let yj = y[i][0] * j[0][k].mid + y[i][1] * j[1][k].mid;
            let identity = if i == k { 1.0 } else { 0.0 };
            let spread = y[i][0].abs() * j[0][k].rad + y[i][1].abs() * j[1][k].rad;
            rad += ((identity - yj).abs() + spread) * h[k];
            size += (y[i][0].abs() * j[0][k].mid.abs() + y[i][1].abs() * j[1][k].mid.abs() + 1.0)
                * h[k];
        }
        rad += F64_SLACK * size;
        if centre - rad > h[i] || centre + rad < -h[i] {
            return Verdict::None;
        }
        proven &= centre.abs() + rad < h[i];
    }
    if proven {
        Verdict::One(y)
    } else {
        undecided
    }
}

/// What a box's Newton knows of it.
#[derive(Clone, Copy)]
enum Seek {
    /// One root, reached with Y kept in the box (`Verdict::One`).
    Proven([[f64; 2]; 2]),
    /// At most one (`Verdict::Unique`): a root there is reached in a few
    /// steps from the middle, as G is one-to-one and nearly linear over the
    /// box; Newton pushed against the box's edge twice running, or slower
    /// than `tuning::exact_method::UNIQUE_STEPS`, gives up and leaves the box undecided.
    Unique,
    /// A floor box: whatever Newton reaches.
    Floor,
}

/// Newton on G from the box's middle, kept in the box: a full step where it
/// stays in the box, else the simplified step with Y where the box is
/// proven (it stays), else clamped. The root where M is on the ray to
/// rounding; None where it does not converge.
fn newton(
    surface: &Surface,
    patch: &Patch,
    ray: &Ray,
    planes: [DVec3; 2],
    seek: Seek,
    values: &mut Vec<f64>,
    work: &mut Work,
) -> Option<Root> {
    let lo = DVec2::new(patch.search[0].lo, patch.search[1].lo);
    let hi = DVec2::new(patch.search[0].hi, patch.search[1].hi);
    let mut x = patch.middle();
    // Distances are relative to how far the point is from the ray's
    // origin and from the world's (the point where M is, not the box's
    // middle, which may be where M is undefined).
    let reach = |p: DVec3| p.distance(ray.origin) + p.abs().max_element();
    let steps = match seek {
        Seek::Unique => UNIQUE_STEPS,
        Seek::Proven(_) | Seek::Floor => MAX_STEPS,
    };
    let mut pushed = false;
    for _ in 0..steps {
        work.steps += 1;
        let e = surface.eval(x.x, x.y, values);
        let tolerance = 1e-12 * reach(e.point).max(1e-300);
        let gap = e.point - ray.origin;
        let g = DVec2::new(planes[0].dot(gap), planes[1].dot(gap));
        if !g.is_finite() {
            return None;
        }
        let j = [
            [planes[0].dot(e.d_a), planes[0].dot(e.d_b)],
            [planes[1].dot(e.d_a), planes[1].dot(e.d_b)],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let full = DVec2::new(
            (j[1][1] * g.x - j[0][1] * g.y) / det,
            (j[0][0] * g.y - j[1][0] * g.x) / det,
        );
        let inside = |p: DVec2| p.is_finite() && p.cmpge(lo).all() && p.cmple(hi).all();
        let mut next = x - full;
        let outside = !inside(next);
        if outside {
            if let Seek::Proven(y) = seek {
                next = x - DVec2::new(y[0][0] * g.x + y[0][1] * g.y, y[1][0] * g.x + y[1][1] * g.y);
            }
            next = next.clamp(lo, hi);
            if pushed && matches!(seek, Seek::Unique) && g.length() > tolerance {
                return None;
            }
        }
        pushed = outside;
        let moved = next - x;
        x = next;
        if g.length() <= tolerance || moved.abs().cmple((hi - lo) * 1e-15).all() {
            let e = surface.eval(x.x, x.y, values);
            let t = (e.point - ray.origin).dot(ray.dir) / ray.dir.length_squared();
            let off = e.point.distance(ray.at(t));
            if off.is_nan() || off > 1e-9 * reach(e.point) {
                return None;
            }
            return Some(Root {
                ab: x,
                t,
                normal: e.d_a.cross(e.d_b),
                certain: false,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::BoundaryPlan;

    /// Cells a side of the reference mesh.
    const MESH: usize = 120;
    /// Rays per surface.
    const RAYS: usize = 48;

    /// A hit of the reference: where the ray meets one triangle of the mesh,
    /// and that triangle's diameter (the reference's own uncertainty).
    struct Hit {
        t: f64,
        size: f64,
    }

    /// The independent reference: the surface sampled on a `MESH`² grid in
    /// plain f64, each cell two triangles, and the ray's hits with every
    /// triangle (Möller–Trumbore). Hits a mesh cannot place are left out:
    /// cells at the rectangle's edge (a root there may be on the face or
    /// just off it), cells not flat (a pole or a fold inside: the triangles
    /// bridge it), and rays within 75° of a triangle's plane (grazing: the
    /// chord and the surface part).
    fn mesh_hits(surface: &Surface, ray: &Ray) -> Vec<Hit> {
        let face = surface.map.ranges;
        let mut scratch = Vec::new();
        let at = |i: f64, j: f64, scratch: &mut Vec<f64>| {
            let a = face[0].lerp(i / MESH as f64);
            let b = face[1].lerp(j / MESH as f64);
            surface.point(a, b, scratch)
        };
        let mut hits = Vec::new();
        for i in 0..MESH {
            for j in 0..MESH {
                let (fi, fj) = (i as f64, j as f64);
                let corners = [
                    at(fi, fj, &mut scratch),
                    at(fi + 1.0, fj, &mut scratch),
                    at(fi + 1.0, fj + 1.0, &mut scratch),
                    at(fi, fj + 1.0, &mut scratch),
                ];
                if !corners.iter().all(|c| c.is_finite()) {
                    continue;
                }
                let middle = at(fi + 0.5, fj + 0.5, &mut scratch);
                let size = corners[0]
                    .distance(corners[2])
                    .max(corners[1].distance(corners[3]));
                let chord = 0.25 * corners.iter().sum::<DVec3>();
                let flat = middle.is_finite() && middle.distance(chord) <= 0.05 * size;
                let inner = (2..MESH - 2).contains(&i) && (2..MESH - 2).contains(&j);
                for [p, q, r] in [
                    [corners[0], corners[1], corners[2]],
                    [corners[0], corners[2], corners[3]],
                ] {
                    let Some((t, cos)) = triangle(ray, p, q, r) else {
                        continue;
                    };
                    if inner && flat && cos > 0.26 {
                        hits.push(Hit { t, size });
                    }
                }
            }
        }
        hits
    }

    /// Where `ray` meets the triangle pqr, and the cosine of its angle to
    /// the triangle's normal.
    fn triangle(ray: &Ray, p: DVec3, q: DVec3, r: DVec3) -> Option<(f64, f64)> {
        let (e1, e2) = (q - p, r - p);
        let h = ray.dir.cross(e2);
        let det = e1.dot(h);
        if det == 0.0 {
            return None;
        }
        let s = ray.origin - p;
        let x = s.dot(h) / det;
        let k = s.cross(e1);
        let y = ray.dir.dot(k) / det;
        if !(0.0..=1.0).contains(&x) || y < 0.0 || x + y > 1.0 {
            return None;
        }
        let t = e2.dot(k) / det;
        let normal = e1.cross(e2).normalize();
        Some((t, normal.dot(ray.dir.normalize()).abs()))
    }

    /// Rays from far round the surface (a Fibonacci sphere) at points of it
    /// (a Kronecker sequence in its rectangle), so each ray meets it.
    fn rays(surface: &Surface) -> Vec<Ray> {
        let face = surface.map.ranges;
        let mut scratch = Vec::new();
        let targets: Vec<DVec3> = (1..=4 * RAYS)
            .map(|n| {
                let (a, b) = (
                    (n as f64 * 0.618_034).fract(),
                    (n as f64 * 0.754_878).fract(),
                );
                surface.point(face[0].lerp(a), face[1].lerp(b), &mut scratch)
            })
            .filter(|p| p.is_finite())
            .take(RAYS)
            .collect();
        let (lo, hi) = targets
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(*p), hi.max(*p))
            });
        let (centre, reach) = (0.5 * (lo + hi), 3.0 * (hi - lo).length().max(1.0));
        targets
            .iter()
            .enumerate()
            .map(|(n, target)| {
                let z = 1.0 - 2.0 * (n as f64 + 0.5) / RAYS as f64;
                let turn = n as f64 * 2.399_963;
                let rim = (1.0 - z * z).sqrt();
                let origin = centre + reach * DVec3::new(rim * turn.cos(), rim * turn.sin(), z);
                Ray::new(origin, *target - origin)
            })
            .collect()
    }

    /// No root missed, and every root real: for rays at every kind of
    /// boundary surface of the examples and of the solids that defeat
    /// sampled Newton, each hit of a dense f64 mesh of the surface (an
    /// independent reference: no intervals, no Newton) has a root of the
    /// search within the hit's cell, and the nearest root is not beyond
    /// the nearest hit. Every root the search returns is a real one: the
    /// plain f64 point of the surface at its parameters is on the ray (to
    /// 1e-9 of the distance) and its parameters are on the face.
    #[test]
    fn the_search_finds_every_root_a_dense_mesh_finds() {
        let solids = crate::example_solids()
            .into_iter()
            .map(|(path, solid)| (path.display().to_string(), solid))
            .chain(
                crate::hard_solids()
                    .into_iter()
                    .map(|(what, solid)| (what.to_string(), solid)),
            );
        let mut scratch = Scratch::default();
        let mut values = Vec::new();
        let (mut compared, mut found) = (0, 0);
        for (name, solid) in solids {
            for surface in &BoundaryPlan::of(&solid).surfaces {
                if surface.tree.nodes.is_empty() {
                    continue;
                }
                for ray in rays(surface) {
                    let span = (0.0, f64::INFINITY);
                    let sure = mesh_hits(surface, &ray);
                    let roots = roots(surface, &ray, span, &mut scratch);
                    let length = ray.dir.length();
                    let near = |t: f64, hit_t: f64, size: f64| (t - hit_t).abs() * length <= size;
                    for hit in &sure {
                        compared += 1;
                        assert!(
                            roots.iter().any(|r| near(r.t, hit.t, hit.size)),
                            "{name}, {:?}: the mesh meets {ray:?} at t = {} (cell {}); the search finds {:?}",
                            surface.face,
                            hit.t,
                            hit.size,
                            roots.iter().map(|r| r.t).collect::<Vec<_>>()
                        );
                    }
                    for root in &roots {
                        found += 1;
                        let point = surface.point(root.ab.x, root.ab.y, &mut values);
                        // Newton's own measure of "on the ray".
                        let scale = point.distance(ray.origin) + point.abs().max_element();
                        assert!(
                            point.distance(ray.at(root.t)) <= 1e-9 * scale,
                            "{name}, {:?}: root {root:?} is {} off the ray",
                            surface.face,
                            point.distance(ray.at(root.t))
                        );
                        let face = surface.map.ranges;
                        assert!(
                            (0..2).all(|k| {
                                let slack = EDGE_TOLERANCE * face[k].width();
                                (face[k].lo - slack..=face[k].hi + slack).contains(&root.ab[k])
                            }),
                            "{name}, {:?}: root {root:?} off the face",
                            surface.face
                        );
                    }
                    let first = nearest(surface, &ray, span, &mut scratch, &mut Work::default());
                    if let Some(hit) = sure.iter().min_by(|p, q| p.t.total_cmp(&q.t)) {
                        let first = first.expect("a hit but no nearest root");
                        assert!(
                            first.t * length <= hit.t * length + hit.size,
                            "{name}, {:?}: nearest root at {} beyond the mesh's {}",
                            surface.face,
                            first.t,
                            hit.t
                        );
                    }
                }
            }
        }
        assert!(
            compared > 1000 && found > 1000,
            "{compared} hits, {found} roots"
        );
    }
}
