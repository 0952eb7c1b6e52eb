//! Mass properties of a solid by quadrature with the exact Jacobian: the
//! volume ∫|det J|, the boundary's area ∫|∂M/∂a × ∂M/∂b| over its surfaces,
//! the centroid and the inertia tensor about it (unit density), and the
//! bounding box. Each integral is Gauss–Legendre, 4 nodes in each of
//! `PIECES` pieces a parameter, taken twice (`PIECES` and twice as many):
//! the finer value is reported, the difference as its error estimate.
//!
//! Where the map is one-to-one, ∫|det J| is the volume of the image. Where
//! it folds (see [`crate::folds`]) a point covered twice counts twice, and
//! faces inside the image count in the area: [`Measures::folds`] says so,
//! and [`Measures::image_volume`] is the image's own volume, by casting a
//! grid of rays through it and summing the parts inside (membership with
//! the exact Jacobian decides them, fold crossings included).

use crate::expr::Tape;
use crate::geom::{DMat3, DVec2, DVec3, Ray};
use crate::intersect::Intersector;
use crate::plan::enclosure::{halves, Patch};
use crate::plan::{BoundaryPlan, Surface};
use crate::render::cpu::CpuRenderer;
use crate::search;
use crate::solid::{Range, Solid, BOUNDS_MARGIN};
use rayon::prelude::*;

/// 4-point Gauss–Legendre nodes and weights on [−1, 1].
const NODES: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
const WEIGHTS: [f64; 4] = [
    0.347_854_845_137_453_8,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_8,
];
/// Pieces a parameter's range is cut into, in the coarser of the two rules.
pub const PIECES: usize = 8;
/// Samples a side of each face's grid for the bounding box, in the finer of
/// the two grids (the corners included).
const BOX_SAMPLES: usize = 129;
/// Rays a side of the grid that measures a folded map's image, in the
/// finer of the two grids.
const IMAGE_RAYS: usize = 48;

/// A value and an estimate of its error.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// The value (the finer rule's).
    pub value: f64,
    /// |finer − coarser|: the error estimate.
    pub error: f64,
}

impl Estimate {
    fn of(fine: f64, coarse: f64) -> Estimate {
        Estimate {
            value: fine,
            error: (fine - coarse).abs(),
        }
    }
}

/// What `tpps measure` reports (as JSON by its field names; `bounds` as
/// `{"min": …, "max": …}`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Measures {
    /// ∫|det J| over the parameter box: the volume where M is one-to-one.
    pub volume: Estimate,
    /// Where the map folds or overlaps, the volume of its image (less than `volume`
    /// where points are covered more than once); None where it does not
    /// fold and `volume` is the image's.
    pub image_volume: Option<Estimate>,
    /// ∫ det J: its sign is the orientation; |it| < volume when M folds.
    pub signed_volume: Estimate,
    /// The boundary surfaces' area.
    pub area: Estimate,
    /// The centroid, ∫M|det J| / volume.
    pub centroid: [Estimate; 3],
    /// The inertia tensor about the centroid at unit density, row by row.
    pub inertia: [[Estimate; 3]; 3],
    /// The smallest and largest coordinates of the boundary: each the
    /// extreme attained (a grid over each face, climbed), its error the
    /// larger of the change from a grid half as fine and the gap to the
    /// certified bound (`enclosed_top`), so that the true extreme lies
    /// within it; infinite where the boundary is unbounded (a pole).
    #[serde(serialize_with = "min_max")]
    pub bounds: [[Estimate; 3]; 2],
    /// Whether the map covers part of its image twice without folding
    /// (W0004): then too the integrals count it twice, and
    /// `image_volume` is the image's volume.
    pub overlaps: bool,
    /// Whether the map folds (W0002): then the integrals count covered
    /// points more than once.
    pub folds: bool,
}

/// Serialises bounds as `{"min": [..], "max": [..]}`.
fn min_max<S: serde::Serializer>(bounds: &[[Estimate; 3]; 2], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeStruct;
    let mut out = s.serialize_struct("Bounds", 2)?;
    out.serialize_field("min", &bounds[0])?;
    out.serialize_field("max", &bounds[1])?;
    out.end()
}

/// The nodes and weights of the rule on `range` in `pieces` pieces.
fn rule(range: Range, pieces: usize) -> Vec<(f64, f64)> {
    let h = range.width() / pieces as f64;
    (0..pieces)
        .flat_map(|i| {
            let mid = range.lo + (i as f64 + 0.5) * h;
            NODES
                .iter()
                .zip(WEIGHTS)
                .map(move |(x, w)| (mid + 0.5 * h * x, 0.5 * h * w))
        })
        .collect()
}

/// The raw moments of the solid with `pieces` pieces a parameter: ∫|det J|,
/// ∫det J, ∫M|det J|, ∫M⊗M|det J|.
fn moments(solid: &Solid, pieces: usize) -> (f64, f64, DVec3, DMat3) {
    let mut outputs = solid.point().to_vec();
    outputs.extend(solid.jacobian().concat());
    let tape = Tape::new(solid.graph(), &outputs);
    let [us, vs, ws] = solid.ranges().map(|r| rule(r, pieces));
    let (mut scratch, mut out) = (Vec::new(), [0.0; 12]);
    let (mut volume, mut signed, mut first, mut second) = (0.0, 0.0, DVec3::ZERO, DMat3::ZERO);
    for &(u, wu) in &us {
        for &(v, wv) in &vs {
            for &(w, ww) in &ws {
                tape.eval_into([u, v, w], &mut scratch, &mut out);
                let det = DMat3::from_cols_slice(&out[3..12]).determinant();
                let m = DVec3::from_slice(&out[0..3]);
                if !det.is_finite() || !m.is_finite() {
                    continue;
                }
                let weight = wu * wv * ww;
                let mass = det.abs() * weight;
                volume += mass;
                signed += det * weight;
                first += m * mass;
                second += DMat3::from_cols(m * m.x, m * m.y, m * m.z) * mass;
            }
        }
    }
    (volume, signed, first, second)
}

/// ∫|∂M/∂a × ∂M/∂b| over every boundary surface of `plan`, `pieces` a
/// side.
fn area(plan: &BoundaryPlan, pieces: usize) -> f64 {
    let mut scratch = Vec::new();
    plan.boundary()
        .map(|surface| {
            let [a_rule, b_rule] = surface.map.ranges.map(|r| rule(r, pieces));
            let mut sum = 0.0;
            for &(a, wa) in &a_rule {
                for &(b, wb) in &b_rule {
                    let e = surface.eval(a, b, &mut scratch);
                    let element = e.d_a.cross(e.d_b).length();
                    if element.is_finite() {
                        sum += element * wa * wb;
                    }
                }
            }
            sum
        })
        .sum()
}

/// The least and greatest coordinates over the boundary surfaces: on each
/// surface, its n × n grid's extreme sample along each axis, each then
/// climbed to the extreme near it (a grid's sample falls short of a
/// coordinate's top between samples, by a cell's curvature).
fn extent(plan: &BoundaryPlan, n: usize) -> (DVec3, DVec3) {
    let mut scratch = Vec::new();
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for surface in plan.boundary() {
        let [ra, rb] = surface.map.ranges;
        let last = (n - 1) as f64;
        let grid: Vec<DVec2> = (0..n * n)
            .map(|k| {
                DVec2::new(
                    ra.lerp((k % n) as f64 / last),
                    rb.lerp((k / n) as f64 / last),
                )
            })
            .collect();
        let cell = DVec2::new(ra.width(), rb.width()) / last;
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut height = |ab: DVec2| {
                    let p = surface.point(ab.x, ab.y, &mut scratch);
                    Some(sign * p[axis]).filter(|_| p.is_finite())
                };
                let Some((top, at)) = grid
                    .iter()
                    .filter_map(|&ab| Some((height(ab)?, ab)))
                    .max_by(|x, y| x.0.total_cmp(&y.0))
                else {
                    continue;
                };
                let top = climb(&mut height, (top, at), cell, [ra, rb]);
                match sign > 0.0 {
                    true => hi[axis] = hi[axis].max(top),
                    false => lo[axis] = lo[axis].min(-top),
                }
            }
        }
    }
    (lo, hi)
}

/// Boxes one extreme's branch and bound (`enclosed_top`) halves, at most.
const EXTREME_BOXES: usize = 20_000;

/// The greatest `sign`·M[axis] over `surface`, certified: (the greatest
/// value attained at a box's middle, an upper bound of every value). A
/// branch and bound over the surface's enclosure tree: the box whose
/// interval bound (`Patch::exactly`, outward rounded) reaches highest is
/// halved until that bound is within `tolerance` of what is attained, or
/// `EXTREME_BOXES` are spent (then the bound says how far it may reach). A
/// box where M is unbounded bounds it by +∞.
fn enclosed_top(surface: &Surface, axis: usize, sign: f64, tolerance: f64) -> (f64, f64) {
    struct Candidate {
        upper: f64,
        ab: [Range; 2],
    }
    impl PartialEq for Candidate {
        fn eq(&self, other: &Self) -> bool {
            self.upper == other.upper
        }
    }
    impl Eq for Candidate {}
    impl PartialOrd for Candidate {
        fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Candidate {
        fn cmp(&self, other: &Self) -> std::cmp::Ordering {
            self.upper.total_cmp(&other.upper)
        }
    }
    let (mut intervals, mut values) = (Vec::new(), Vec::new());
    let mut attained = f64::NEG_INFINITY;
    let mut candidate = |ab: [Range; 2], attained: &mut f64| {
        let patch = Patch::exactly(surface, ab, &mut intervals);
        let bound = patch.bounds[axis];
        let upper = if sign > 0.0 { bound.hi } else { -bound.lo };
        let middle = surface.point(ab[0].lerp(0.5), ab[1].lerp(0.5), &mut values);
        if middle.is_finite() {
            *attained = attained.max(sign * middle[axis]);
        }
        Candidate {
            upper: if upper.is_nan() { f64::INFINITY } else { upper },
            ab,
        }
    };
    let face = surface.map.ranges;
    let mut heap: std::collections::BinaryHeap<Candidate> = surface
        .tree
        .nodes
        .iter()
        .filter(|n| n.children.is_none())
        .map(|n| n.ab)
        .chain(surface.tree.nodes.is_empty().then_some(face))
        .map(|ab| candidate(ab, &mut attained))
        .collect();
    for _ in 0..EXTREME_BOXES {
        let Some(top) = heap.pop() else { break };
        if top.upper <= attained + tolerance {
            return (attained, top.upper.max(attained));
        }
        let relative = |k: usize| top.ab[k].width() / face[k].width();
        let axis = usize::from(relative(1) > relative(0));
        for half in halves(top.ab, axis) {
            heap.push(candidate(half, &mut attained));
        }
    }
    let upper = heap.peek().map_or(attained, |c| c.upper.max(attained));
    (attained, upper)
}

/// The extreme of `sign`·M[axis] over the boundary (the least coordinate
/// for sign −1): the most extreme of the grids' `fine` value and the
/// branch and bound's attained ones, with the error that covers both the
/// grids' change and the certified bound.
fn certified_extreme(
    plan: &BoundaryPlan,
    axis: usize,
    sign: f64,
    fine: f64,
    coarse: f64,
) -> Estimate {
    let scale = 1.0 + fine.abs();
    let (mut attained, mut upper) = (sign * fine, sign * fine);
    for surface in plan.boundary() {
        let (a, u) = enclosed_top(surface, axis, sign, 1e-10 * scale);
        attained = attained.max(a);
        upper = upper.max(u);
    }
    Estimate {
        value: sign * attained,
        error: (fine - coarse).abs().max(upper - attained),
    }
}

/// The greatest `height` near `at` (where it is `top`) within `ranges`: a
/// pattern search from steps of `step`, each halved where no neighbour is
/// higher, down to 10⁻¹² of the ranges.
fn climb(
    height: &mut dyn FnMut(DVec2) -> Option<f64>,
    (mut top, mut at): (f64, DVec2),
    mut step: DVec2,
    [ra, rb]: [Range; 2],
) -> f64 {
    let least = 1e-12 * step.length();
    let (lo, hi) = (DVec2::new(ra.lo, rb.lo), DVec2::new(ra.hi, rb.hi));
    while step.length() > least {
        let around = [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ];
        let higher = around
            .iter()
            .map(|&(x, y)| (at + step * DVec2::new(x as f64, y as f64)).clamp(lo, hi))
            .filter_map(|ab| Some((height(ab)?, ab)))
            .filter(|&(h, _)| h > top)
            .max_by(|x, y| x.0.total_cmp(&y.0));
        match higher {
            Some((h, ab)) => (top, at) = (h, ab),
            None => step *= 0.5,
        }
    }
    top
}

/// The inertia tensor about the centroid from the raw moments.
fn inertia(volume: f64, first: DVec3, second: DMat3) -> (DVec3, DMat3) {
    let centroid = first / volume;
    let c = centroid;
    let central = second - DMat3::from_cols(c * c.x, c * c.y, c * c.z) * volume;
    let trace = central.x_axis.x + central.y_axis.y + central.z_axis.z;
    (
        centroid,
        DMat3::from_diagonal(DVec3::splat(trace)) - central,
    )
}

/// The volume of the image by the midpoint rule over an n × n grid of rays
/// along z through the solid's box (widened like the bounding sphere): on
/// each ray the boundary crossings (`crossings`: the ray's t of each up to
/// the length given) cut it into parts, each inside the image or outside
/// throughout, as its middle is (`Intersector::contains`).
fn image_volume(
    solid: &Solid,
    crossings: &(dyn Fn(&Ray, f64) -> Vec<f64> + Sync),
    intersector: &Intersector,
    n: usize,
) -> f64 {
    let bounds = solid.bounds();
    let pad = 0.5 * (BOUNDS_MARGIN - 1.0) * (bounds.max - bounds.min);
    let (lo, hi) = (bounds.min - pad, bounds.max + pad);
    let size = hi - lo;
    let lengths: f64 = (0..n * n)
        .into_par_iter()
        .map(|k| {
            let (i, j) = ((k % n) as f64 + 0.5, (k / n) as f64 + 0.5);
            let x = lo.x + i / n as f64 * size.x;
            let y = lo.y + j / n as f64 * size.y;
            let ray = Ray::new(DVec3::new(x, y, lo.z), DVec3::Z);
            let mut cuts = crossings(&ray, size.z);
            cuts.sort_by(f64::total_cmp);
            cuts.insert(0, 0.0);
            cuts.push(size.z);
            cuts.windows(2)
                .filter(|part| intersector.contains(ray.at(0.5 * (part[0] + part[1]))))
                .map(|part| part[1] - part[0])
                .sum::<f64>()
        })
        .sum();
    lengths * size.x * size.y / (n * n) as f64
}

/// ∫|det J| alone, by the finer rule.
pub fn volume(solid: &Solid) -> f64 {
    moments(solid, 2 * PIECES).0
}

impl Measures {
    /// Measures `solid`.
    pub fn of(solid: &Solid) -> Measures {
        let (v2, s2, f2, m2) = moments(solid, 2 * PIECES);
        let (v1, s1, f1, m1) = moments(solid, PIECES);
        let (c2, i2) = inertia(v2, f2, m2);
        let (c1, i1) = inertia(v1, f1, m1);
        let plan = BoundaryPlan::of(solid);
        let (a2, a1) = (area(&plan, 2 * PIECES), area(&plan, PIECES));
        let (lo2, hi2) = extent(&plan, BOX_SAMPLES);
        let (lo1, hi1) = extent(&plan, BOX_SAMPLES / 2 + 1);
        let vector =
            |fine: DVec3, coarse: DVec3| std::array::from_fn(|k| Estimate::of(fine[k], coarse[k]));
        let bounds = [(lo2, lo1, -1.0), (hi2, hi1, 1.0)].map(|(fine, coarse, sign)| {
            std::array::from_fn(|axis| {
                certified_extreme(&plan, axis, sign, fine[axis], coarse[axis])
            })
        });
        let folds = solid.folds().fold.is_some();
        let overlaps = !folds && solid.overlap().is_some();
        let image_volume = (folds || overlaps).then(|| {
            let intersector = Intersector::with_plan(solid, &plan);
            // A fold's crossings are the CPU renderer's (its fold search);
            // a map that overlaps without folding is cut at the faces'
            // crossings alone, which the certified search finds.
            let renderer = folds.then(|| CpuRenderer::with_plan(solid, plan.clone()));
            let crossings = |ray: &Ray, length: f64| -> Vec<f64> {
                if let Some(renderer) = &renderer {
                    return renderer.crossings(ray, length);
                }
                let mut scratch = search::Scratch::default();
                plan.boundary()
                    .flat_map(|s| search::roots(s, ray, (0.0, length), &mut scratch))
                    .map(|root| root.t)
                    .collect()
            };
            Estimate::of(
                image_volume(solid, &crossings, &intersector, IMAGE_RAYS),
                image_volume(solid, &crossings, &intersector, IMAGE_RAYS / 2),
            )
        });
        Measures {
            volume: Estimate::of(v2, v1),
            image_volume,
            signed_volume: Estimate::of(s2, s1),
            area: Estimate::of(a2, a1),
            centroid: vector(c2, c1),
            inertia: std::array::from_fn(|r| vector(i2.row(r), i1.row(r))),
            bounds,
            overlaps,
            folds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_cube_is_measured_exactly() {
        let solid = crate::check_source("M = (u, v, w)").unwrap().solid;
        let m = Measures::of(&solid);
        assert!((m.volume.value - 1.0).abs() < 1e-9, "{m:?}");
        assert!((m.area.value - 6.0).abs() < 1e-9);
        assert!(m.centroid.iter().all(|c| (c.value - 0.5).abs() < 1e-9));
        // A unit cube about its centre: 1/6 on the diagonal.
        assert!((m.inertia[0][0].value - 1.0 / 6.0).abs() < 1e-9);
        assert!(m.inertia[0][1].value.abs() < 1e-9);
        assert_eq!(m.bounds[1][2].value, 1.0);
    }

    /// A coordinate's top between grid samples is found: a spherical shell
    /// of outer radius 1.3 whose azimuth's samples miss its widest points
    /// (w from 0.1) reaches ±1.3 along x and y.
    #[test]
    fn bounds_reach_between_the_samples() {
        let source = "param v in [0.5, pi]\nparam w in [0.1, 2*pi + 0.1]\nr = 1 + 0.3*u\nM = (r*sin(v)*cos(w), r*sin(v)*sin(w), r*cos(v))";
        let solid = crate::check_source(source).unwrap().solid;
        let m = Measures::of(&solid);
        for k in 0..2 {
            let (lo, hi) = (m.bounds[0][k], m.bounds[1][k]);
            assert!(
                (hi.value - 1.3).abs() < 1e-9 && (lo.value + 1.3).abs() < 1e-9,
                "{m:?}"
            );
            assert!(hi.error < 1e-9, "{hi:?}");
        }
    }

    /// The bounds' error covers the truth, against closed forms: a steep
    /// end (sqrt near its domain's edge: z from √0.02 to √1.02) and a wave
    /// between samples (a torus whose ring radius waves 8 times; its tube
    /// reaches z = ±0.5 exactly).
    #[test]
    fn the_bounds_error_covers_the_truth() {
        let cases = [
            (
                "M = (u, v, sqrt(w + 0.02))",
                2,
                0.02f64.sqrt(),
                1.02f64.sqrt(),
            ),
            (
                "param v in [0, 2*pi]\nparam w in [0, 2*pi]\nR = 2 + 0.3*sin(8*v)\nr = 0.5*u\n\
                 M = ((R + r*cos(w))*cos(v), (R + r*cos(w))*sin(v), r*sin(w))",
                2,
                -0.5,
                0.5,
            ),
        ];
        for (source, axis, lo, hi) in cases {
            let solid = crate::check_source(source).unwrap().solid;
            let m = Measures::of(&solid);
            for (got, truth) in [(m.bounds[0][axis], lo), (m.bounds[1][axis], hi)] {
                assert!(
                    (got.value - truth).abs() <= got.error && got.error < 1e-6,
                    "{source}: {got:?}, truth {truth}"
                );
            }
        }
    }

    /// A pole between the grid's samples (z = w + 0.1/(w − 0.61)) makes
    /// the boundary unbounded along z: the bounds say so with an infinite
    /// error, not the finite extreme the grid happened to sample; x stays
    /// exact.
    #[test]
    fn a_pole_between_the_samples_leaves_the_bound_open() {
        let solid = crate::check_source("M = (u, v, w + 0.1/(w - 0.61))")
            .unwrap()
            .solid;
        let m = Measures::of(&solid);
        assert_eq!(m.bounds[1][2].error, f64::INFINITY, "{:?}", m.bounds);
        assert_eq!(m.bounds[0][2].error, f64::INFINITY, "{:?}", m.bounds);
        assert!((m.bounds[1][0].value - 1.0).abs() <= m.bounds[1][0].error);
        assert!(m.bounds[1][0].error < 1e-9, "{:?}", m.bounds[1][0]);
    }

    /// A disc covered twice (a radius through zero, W0004) measures its
    /// image: π for the unit disc a unit high, within the error stated,
    /// where ∫|det J| counts it twice (2π).
    #[test]
    fn an_overlapping_cylinder_measures_its_image() {
        let source = "param u in [-1, 1]\nM = (u*cos(2*pi*v), u*sin(2*pi*v), w)";
        let solid = crate::check_source(source).unwrap().solid;
        let m = Measures::of(&solid);
        assert!(m.overlaps && !m.folds, "{m:?}");
        let image = m.image_volume.expect("the image is measured");
        let pi = std::f64::consts::PI;
        assert!(
            (image.value - pi).abs() <= image.error && image.error < 0.1,
            "{image:?}"
        );
        assert!((m.volume.value - 2.0 * pi).abs() < 1e-9);
    }
}
