//! Exact ray–solid intersection on the CPU, in f64.
//!
//! A segment N(t) = P + t (Q − P) meets the solid's boundary where one
//! parameter sits at an end of its range. On each boundary surface the
//! certified search (`crate::search`) finds every point where the line
//! meets it, so the hits and the inside intervals miss no crossing. The
//! solutions of a face's system outside the ranges, which the paper's
//! experiment lists too, come from Newton's method on M(a, b) − N(t) = 0
//! from a grid of starts, with the exact Jacobian [∂M/∂a, ∂M/∂b, −(Q−P)]:
//! they are reported, not relied on.

use crate::expr::{Param, Tape};
use crate::geom::{solve3, DVec3, Ray};
use crate::plan::{BoundaryPlan, Surface};
use crate::preimage::{column, Preimages};
use crate::search;
use crate::solid::{FaceId, Range, Solid};
use crate::tuning::exact_method::EDGE_TOLERANCE;

/// Newton starts per free parameter for the solutions outside the ranges:
/// an n×n grid over the face.
const START_GRID: usize = 3;
const MAX_STEPS: usize = 60;

/// One solution of a face system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    /// The face whose system it solves.
    pub face: FaceId,
    /// u, v, w at the solution (the fixed one at its end).
    pub params: [f64; 3],
    /// Position along the segment: P at 0, Q at 1.
    pub t: f64,
    /// Whether the free parameters lie in their ranges (within the
    /// renderers' edge tolerance): a hit, found by the certified search.
    /// Otherwise a solution beyond the face, found by Newton.
    pub in_range: bool,
}

/// Where the segment crosses the fold surface (det J = 0) of a folded
/// solid: it enters or leaves the image there with no face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// u, v, w of the image's point there (on the fold).
    pub params: [f64; 3],
    /// Position along the segment: P at 0, Q at 1.
    pub t: f64,
}

/// Membership samples along the segment, between which a change of
/// membership away from a face is bisected: a fold crossing, or a tear
/// where M jumps.
const FOLD_SAMPLES: usize = 256;

/// What a segment meets: the roots of every face system, and the parts
/// of it inside the solid.
#[derive(Clone, Debug, PartialEq)]
pub struct Intersection {
    /// Every distinct solution, per face in the paper's order, nearest first.
    pub roots: Vec<Root>,
    /// Parts of the segment (t in [0, 1]) inside the solid, as [t_in, t_out].
    pub inside: Vec<[f64; 2]>,
    /// Crossings of a fold surface in t in [0, 1] (a folded solid only),
    /// nearest first.
    pub folds: Vec<Crossing>,
    /// The other crossings of the image's boundary on no face, t in
    /// [0, 1], nearest first: where M stops being defined inside the
    /// ranges (`u^u` at u = 0), or jumps (atan2 across its cut).
    pub edges: Vec<Crossing>,
}

impl Intersection {
    /// The solutions on the solid's boundary.
    pub fn hits(&self) -> impl Iterator<Item = &Root> {
        self.roots.iter().filter(|r| r.in_range)
    }

    /// Its hits and inside intervals as a record (JSON by serde), each hit's
    /// face by its name in `solid` (`fold` for a fold crossing, `edge` for
    /// one of `edges`).
    pub fn record(&self, solid: &Solid) -> IntersectionRecord {
        let hit = |face: String, [u, v, w]: [f64; 3], t: f64| NamedHit { face, u, v, w, t };
        let hits = self
            .hits()
            .map(|r| hit(solid.face_name(r.face), r.params, r.t))
            .chain(self.folds.iter().map(|f| hit("fold".into(), f.params, f.t)))
            .chain(self.edges.iter().map(|e| hit("edge".into(), e.params, e.t)))
            .collect();
        IntersectionRecord {
            hits,
            inside: self.inside.clone(),
        }
    }
}

/// What `tpps intersect --json` writes of a solid: [`Intersection::record`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct IntersectionRecord {
    /// The hits on the boundary, then the fold crossings.
    pub hits: Vec<NamedHit>,
    /// Parts of the segment inside the solid, as [t_in, t_out].
    pub inside: Vec<[f64; 2]>,
}

/// A hit of an [`IntersectionRecord`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct NamedHit {
    /// The face's name (`u=0`, or the range's end), or `fold`.
    pub face: String,
    /// u at the hit.
    pub u: f64,
    /// v at the hit.
    pub v: f64,
    /// w at the hit.
    pub w: f64,
    /// Position along the segment: P at 0, Q at 1.
    pub t: f64,
}

/// A solid prepared for repeated intersection: the plan's surfaces (their
/// tapes give M and its partials), and M with its full Jacobian for
/// point-inclusion tests.
pub struct Intersector {
    surfaces: Vec<Surface>,
    preimages: Preimages,
    ranges: [Range; 3],
    /// Where the map folds (det J changes sign), if it does: then the
    /// image's boundary has points on no face, found by membership along
    /// the segment.
    fold_region: Option<crate::folds::ParamBox>,
}

impl Intersector {
    /// Prepares `solid` (its boundary surfaces: seams and faces without
    /// area have no rows).
    pub fn new(solid: &Solid) -> Intersector {
        Intersector::with_plan(solid, &BoundaryPlan::of(solid))
    }

    /// [`Intersector::new`] over `plan`, `solid`'s, planned already.
    pub fn with_plan(solid: &Solid, plan: &BoundaryPlan) -> Intersector {
        Intersector {
            surfaces: plan.surfaces.clone(),
            preimages: Preimages::new(
                Tape::new(solid.graph(), &solid.point_and_jacobian()),
                solid.ranges(),
            ),
            ranges: solid.ranges(),
            fold_region: solid.folds().fold,
        }
    }

    /// The ranges of u, v, w.
    pub fn ranges(&self) -> [Range; 3] {
        self.ranges
    }

    fn in_range(&self, p: Param, x: f64) -> bool {
        let r = self.ranges[p as usize];
        let slack = EDGE_TOLERANCE * r.width();
        x >= r.lo - slack && x <= r.hi + slack
    }

    /// Solves all six face systems for the segment P→Q.
    pub fn intersect(&self, p: DVec3, q: DVec3) -> Intersection {
        let mut roots = Vec::new();
        let mut scratch = search::Scratch::default();
        for surface in &self.surfaces {
            let mut found = self.face_roots(surface, p, q, &mut scratch);
            found.sort_by(|a, b| a.t.total_cmp(&b.t));
            roots.extend(found);
        }
        // Membership changes away from every face hit: fold crossings, and
        // tears where M jumps (atan2 across its cut).
        let changes = self.membership_changes(&roots, p, q);
        let (folds, edges): (Vec<Crossing>, Vec<Crossing>) =
            changes.iter().partition(|c| self.on_fold(c.params));
        let mut cuts: Vec<f64> = roots
            .iter()
            .filter(|r| r.in_range && r.t > 0.0 && r.t < 1.0)
            .map(|r| r.t)
            .chain(changes.iter().map(|c| c.t))
            .collect();
        let inside = self.inside_intervals(&mut cuts, p, q);
        Intersection {
            roots,
            inside,
            folds,
            edges,
        }
    }

    /// Where membership changes along the segment away from every face
    /// hit: membership at `FOLD_SAMPLES` points, each change bisected, with
    /// the parameters of the image's point there.
    fn membership_changes(&self, roots: &[Root], p: DVec3, q: DVec3) -> Vec<Crossing> {
        let inside = |t: f64| self.preimage(p.lerp(q, t));
        let mut hits = Vec::new();
        let mut before = (0.0, inside(0.0).is_some());
        for k in 1..=FOLD_SAMPLES {
            let t = k as f64 / FOLD_SAMPLES as f64;
            let here = inside(t).is_some();
            if here != before.1 {
                let (mut lo, mut hi) = (before.0, t);
                for _ in 0..48 {
                    let mid = 0.5 * (lo + hi);
                    if inside(mid).is_some() == before.1 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let at_face = roots.iter().any(|r| r.in_range && (r.t - lo).abs() <= 1e-6);
                // The point on the image's side of the crossing.
                let side = if before.1 { lo } else { hi };
                if let (false, Some(params)) = (at_face, inside(side)) {
                    hits.push(Crossing {
                        params,
                        t: 0.5 * (lo + hi),
                    });
                }
            }
            before = (t, here);
        }
        hits
    }

    /// Where the line through P and Q meets `surface`, a boundary surface:
    /// every point on the face (certified), then the solutions beyond it
    /// (Newton's).
    fn face_roots(
        &self,
        surface: &Surface,
        p: DVec3,
        q: DVec3,
        scratch: &mut search::Scratch,
    ) -> Vec<Root> {
        // A seam (two faces that are one point set inside the solid) and a
        // face without area (an axis, an apex) are no boundary: no rows.
        if !surface.kind.is_boundary() {
            return Vec::new();
        }
        let line = Ray::new(p, q - p);
        let everywhere = (f64::NEG_INFINITY, f64::INFINITY);
        let mut roots: Vec<Root> = search::roots(surface, &line, everywhere, scratch)
            .into_iter()
            .map(|root| Root {
                face: surface.face,
                params: surface.map.params(root.ab.x, root.ab.y),
                t: root.t,
                in_range: true,
            })
            .collect();
        roots.extend(self.outside_roots(surface, p, q));
        roots
    }

    /// The solutions of `surface`'s system beyond its ranges: Newton from a
    /// grid of starts, the distinct roots it converges to off the face.
    fn outside_roots(&self, surface: &Surface, p: DVec3, q: DVec3) -> Vec<Root> {
        let d = q - p;
        let [pa, pb] = surface.map.free;
        let [ra, rb] = surface.map.ranges;
        let scale = 1.0 + p.length().max(q.length());
        let mut scratch = Vec::new();
        let mut out = [0.0; 9];
        let mut eval = |a: f64, b: f64, out: &mut [f64; 9]| {
            let params = surface.map.params(a, b);
            surface.tape.eval_into(params, &mut scratch, out);
            params
        };
        let mut roots: Vec<Root> = Vec::new();
        for i in 0..START_GRID {
            for j in 0..START_GRID {
                let mut a = ra.lerp((i as f64 + 0.5) / START_GRID as f64);
                let mut b = rb.lerp((j as f64 + 0.5) / START_GRID as f64);
                eval(a, b, &mut out);
                // Start t at the point of the line nearest to M(a, b).
                let mut t =
                    (column(&out, 0) - p).dot(d) / d.length_squared().max(f64::MIN_POSITIVE);
                let mut converged = false;
                for _ in 0..MAX_STEPS {
                    eval(a, b, &mut out);
                    let f = column(&out, 0) - p - t * d;
                    let cols = [column(&out, 1), column(&out, 2), -d];
                    let Some(step) = solve3(cols, -f) else {
                        break;
                    };
                    a += step.x;
                    b += step.y;
                    t += step.z;
                    if step.length() <= 1e-14 * scale {
                        converged = true;
                        break;
                    }
                    if f.length() <= 1e-13 * scale {
                        converged = true;
                    }
                }
                let params = eval(a, b, &mut out);
                let residual = (column(&out, 0) - p - t * d).length();
                if !(converged || residual <= 1e-10 * scale) || !residual.is_finite() {
                    continue;
                }
                let on_face = self.in_range(pa, a) && self.in_range(pb, b);
                let duplicate = roots.iter().any(|r| {
                    (r.params[pa as usize] - a).abs() <= 1e-7 * ra.width()
                        && (r.params[pb as usize] - b).abs() <= 1e-7 * rb.width()
                        && (r.t - t).abs() <= 1e-9
                });
                if !on_face && !duplicate {
                    roots.push(Root {
                        face: surface.face,
                        params,
                        t,
                        in_range: false,
                    });
                }
            }
        }
        roots
    }

    /// Splits [0, 1] at the boundary hits and keeps the pieces whose midpoint
    /// lies in the solid.
    /// Whether `params` lie where the fold analysis found det J changing
    /// sign (its region, grown by one of its finest boxes): a membership
    /// change there crosses the fold.
    fn on_fold(&self, params: [f64; 3]) -> bool {
        self.fold_region.is_some_and(|region| {
            (0..3).all(|k| {
                let (r, whole) = (region.0[k], self.ranges[k]);
                let grow = crate::folds::FINEST * whole.width();
                params[k] >= r.lo - grow && params[k] <= r.hi + grow
            })
        })
    }

    /// The parts of the segment inside the solid, between the `cuts` (the
    /// t of every boundary crossing), each part decided at its middle.
    fn inside_intervals(&self, cuts: &mut Vec<f64>, p: DVec3, q: DVec3) -> Vec<[f64; 2]> {
        cuts.push(0.0);
        cuts.push(1.0);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
        let mut inside: Vec<[f64; 2]> = Vec::new();
        for w in cuts.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            if !self.contains(p.lerp(q, mid)) {
                continue;
            }
            match inside.last_mut() {
                Some(last) if last[1] == w[0] => last[1] = w[1],
                _ => inside.push([w[0], w[1]]),
            }
        }
        inside
    }

    /// Whether M(u, v, w) = x for some parameters in range.
    pub fn contains(&self, x: DVec3) -> bool {
        self.preimage(x).is_some()
    }

    /// Parameters in range with M(u, v, w) = x, if there are any: Newton
    /// (`Preimages::from`) from a grid of starts.
    pub fn preimage(&self, x: DVec3) -> Option<[f64; 3]> {
        let mut scratch = Vec::new();
        self.preimages
            .starts(CONTAINS_GRID)
            .find_map(|start| self.preimages.from(start, x, &mut scratch))
    }
}

/// Newton starts per parameter for [`Intersector::contains`].
const CONTAINS_GRID: usize = 4;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::{End, FaceId};

    /// A segment across the ball of radius 2 through its seam (w = 0, the
    /// half plane y = 0, x > 0) meets the sphere where the closed form
    /// says, y = ±√(4 − 1 − 0.04), and nothing else: no row on the seam,
    /// the axis (v = 0, v = π) or the centre (u = 0), which are no
    /// boundary; one inside part, between the two hits.
    #[test]
    fn a_segment_through_the_seam_has_hits_on_the_sphere_only() {
        let source =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/ball.tpps"));
        let solid = crate::check_source(&source.unwrap()).unwrap().solid;
        let (p, q) = (DVec3::new(1.0, -3.0, 0.2), DVec3::new(1.0, 3.0, 0.2));
        let result = Intersector::new(&solid).intersect(p, q);
        let y = (4.0f64 - 1.0 - 0.04).sqrt();
        let t = [(3.0 - y) / 6.0, (3.0 + y) / 6.0];
        let sphere = FaceId::new(Param::U, End::Hi);
        assert!(
            result.roots.iter().all(|r| r.face == sphere),
            "{:?}",
            result.roots
        );
        let hits: Vec<f64> = result.hits().map(|h| h.t).collect();
        assert_eq!(hits.len(), 2, "{hits:?}");
        assert!(
            (hits[0] - t[0]).abs() < 1e-12 && (hits[1] - t[1]).abs() < 1e-12,
            "{hits:?}"
        );
        assert_eq!(result.inside.len(), 1, "{:?}", result.inside);
        let [t_in, t_out] = result.inside[0];
        assert!((t_in - t[0]).abs() < 1e-12 && (t_out - t[1]).abs() < 1e-12);
    }
}
