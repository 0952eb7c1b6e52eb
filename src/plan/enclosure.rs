//! A boundary surface's enclosure tree: its parameter rectangle split
//! adaptively into boxes, each with interval bounds of M, ∂M/∂a and ∂M/∂b
//! over it. Built once per surface at plan time; the certified search
//! (`crate::search`) walks it for every ray.
//!
//! The bounds are inclusions, not samples: interval evaluation of the
//! surface's tape over the box (outward-rounded f64, `expr::interval`),
//! intersected with the mean-value form M(m) + ∂M/∂a(box)·(a − m_a) +
//! ∂M/∂b(box)·(b − m_b), which shrinks quadratically with the box. So every
//! point of the surface over a node's box lies in the node's bounds, near a
//! pole or a wave alike, and the tree covers the whole rectangle.
//!
//! A box is split until its partials are nearly constant over it (their
//! spread, `Patch::spread`, at most `MAX_SPREAD`): there a ray that meets
//! the surface within about 45° of its normal passes the Krawczyk test of
//! `crate::search` at once. Boxes where M is undefined in part, unbounded,
//! or its partials vanish (a pole of the parametrisation, an apex) are split
//! down to `MAX_LEVEL` halvings a side and left uncertain: rays there are
//! solved by the search's own subdivision.

use super::Surface;
use crate::expr::interval::Interval;
use crate::geom::{DVec2, DVec3, Ray};
use crate::solid::Range;

/// The spread of a certain leaf's partials (`Patch::spread`), at most:
/// the Krawczyk contraction of a ray at 45° to the normal is about this,
/// so such rays and all steeper ones are proven at once.
pub const MAX_SPREAD: f64 = 0.5;
/// Halvings of a free parameter's range, at most, in the tree.
pub const MAX_LEVEL: u32 = 8;
/// Nodes of one surface's tree, at most: past it boxes stay unsplit and
/// uncertain (their rays are subdivided by the search).
pub const MAX_NODES: usize = 12_000;
/// How far a box's bounds reach past it on every side, as a fraction of
/// its width, where M is defined there: neighbouring boxes overlap, so a
/// root near a shared edge lies well inside one of them (the Krawczyk test
/// proves only roots inside a box).
pub const INFLATION: f64 = 0.25;
/// A halving helps where a half's spread falls below this fraction of its
/// parent's (a smooth patch's spread shrinks with its box, about halving).
pub const HELPFUL: f64 = 0.9;
/// Halvings a side below which a box is halved whether or not that helps
/// at once: over a large box the partials of a curved surface turn every
/// way, and their spread falls only once the boxes are small.
pub const COARSE: u32 = 3;

/// Interval bounds of a surface over a box of its free parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    /// The box of (a, b) the bounds hold over: the node's box, widened by
    /// `INFLATION` where M is defined around it.
    pub search: [Range; 2],
    /// M at the middle of `search` (the middle of its interval value).
    pub point: DVec3,
    /// How far M at the middle may be from `point`: the half-width of its
    /// interval value, the tape's rounding there.
    pub point_error: f64,
    /// M over `search`.
    pub bounds: [Interval; 3],
    /// ∂M/∂a and ∂M/∂b over `search`.
    pub partials: [[Interval; 3]; 2],
}

impl Patch {
    /// The bounds of `surface` over `ab` widened by `INFLATION` where its
    /// bounds there are sound; over `ab` itself otherwise.
    pub fn over(surface: &Surface, ab: [Range; 2], scratch: &mut Vec<Interval>) -> Patch {
        let inflated = ab.map(|r| Range {
            lo: r.lo - INFLATION * r.width(),
            hi: r.hi + INFLATION * r.width(),
        });
        let patch = Patch::exactly(surface, inflated, scratch);
        if patch.is_sound() {
            return patch;
        }
        Patch::exactly(surface, ab, scratch)
    }

    /// The bounds of `surface` over `search` exactly.
    pub fn exactly(surface: &Surface, search: [Range; 2], scratch: &mut Vec<Interval>) -> Patch {
        let map = &surface.map;
        let mut params = [Interval::point(map.value); 3];
        for (p, r) in map.free.iter().zip(search) {
            params[*p as usize] = Interval::exact(r.lo, r.hi);
        }
        let mut out = [Interval::UNKNOWN; 9];
        surface.tape.eval_intervals(params, scratch, &mut out);
        // M at the middle as intervals too: its f64 value's rounding is
        // covered, so the mean-value form below stays an inclusion.
        let middle = search.map(|r| r.lerp(0.5));
        for (p, m) in map.free.iter().zip(middle) {
            params[*p as usize] = Interval::point(m);
        }
        let mut at_middle = [Interval::UNKNOWN; 9];
        surface.tape.eval_intervals(params, scratch, &mut at_middle);
        let point = DVec3::from(std::array::from_fn(|k| at_middle[k].mid()));
        // Rounded up: the half-width's own rounding is covered.
        let point_error = (0..3)
            .map(|k| (at_middle[k].hi - at_middle[k].lo) * (0.5 + f64::EPSILON))
            .fold(0.0, f64::max);
        let partials = [[out[3], out[4], out[5]], [out[6], out[7], out[8]]];
        // The mean-value form: M(m) + Σ ∂M/∂x(box)·(x − m) over the box
        // (x − m outward rounded).
        let offset: [Interval; 2] = std::array::from_fn(|i| {
            Interval::exact(search[i].lo, search[i].hi) - Interval::point(middle[i])
        });
        let bounds = std::array::from_fn(|k| {
            let mean_value = at_middle[k] + partials[0][k] * offset[0] + partials[1][k] * offset[1];
            out[k].intersect(mean_value)
        });
        Patch {
            search,
            point,
            point_error,
            bounds,
            partials,
        }
    }

    /// Whether every bound is finite and M is defined over the whole box.
    pub fn is_sound(&self) -> bool {
        self.point.is_finite()
            && self.bounds.iter().all(|b| b.is_sound())
            && self.partials.iter().flatten().all(|b| b.is_sound())
    }

    /// The middle of the search box.
    pub fn middle(&self) -> DVec2 {
        DVec2::new(self.search[0].lerp(0.5), self.search[1].lerp(0.5))
    }

    /// How far the partials turn and stretch over the box relative to
    /// their middle: ‖I − A⁺·A(box)‖∞ for A = [∂M/∂a ∂M/∂b] (3×2) and A⁺
    /// the pseudo-inverse of its middle (the turn within the tangent
    /// plane), plus, row by row, |A⁺ᵢ|·Σⱼ|n·Aⱼ(box)| (the tangent plane's
    /// tilt out of itself, n its middle unit normal; a ray at angle θ to
    /// the normal sees it times tan θ, here taken at 45°). It bounds
    /// ‖I − Y·J_G(box)‖ of the search's Krawczyk test for such a ray.
    /// Infinite where the bounds are not sound or the middle partials are
    /// (nearly) parallel.
    pub fn spread(&self) -> f64 {
        if !self.is_sound() {
            return f64::INFINITY;
        }
        let mid = self.partials.map(|v| DVec3::from(v.map(Interval::mid)));
        let gram = [
            [mid[0].dot(mid[0]), mid[0].dot(mid[1])],
            [mid[1].dot(mid[0]), mid[1].dot(mid[1])],
        ];
        let det = gram[0][0] * gram[1][1] - gram[0][1] * gram[1][0];
        if det.is_nan() || det <= 1e-12 * gram[0][0] * gram[1][1] {
            return f64::INFINITY;
        }
        // A⁺ = (AᵀA)⁻¹ Aᵀ, row by row.
        let pinv = [
            (mid[0] * gram[1][1] - mid[1] * gram[0][1]) / det,
            (mid[1] * gram[0][0] - mid[0] * gram[1][0]) / det,
        ];
        let normal = mid[0].cross(mid[1]).normalize();
        let tilt: f64 = self.partials.iter().map(|p| dot(normal, *p).mag()).sum();
        (0..2)
            .map(|i| {
                let turn: f64 = (0..2)
                    .map(|j| {
                        let product = dot(pinv[i], self.partials[j]);
                        let identity = Interval::point(if i == j { 1.0 } else { 0.0 });
                        (identity - product).mag()
                    })
                    .sum();
                turn + pinv[i].length() * tilt
            })
            .fold(0.0, f64::max)
    }

    /// Where the ray is within the bounds: the t it enters and leaves them
    /// at; None where it misses them. Bounds that are not finite hold every
    /// t.
    pub fn span(&self, ray: &Ray) -> Option<(f64, f64)> {
        span(&self.bounds, ray)
    }

    /// The free parameter (0 for a, 1 for b) to halve: the one along which
    /// the bounds stretch farther, or where they are not sound the longer
    /// relative to the face's rectangle `face`.
    pub fn split_axis(&self, face: [Range; 2]) -> usize {
        let reach = |k: usize| {
            let length: f64 = self.partials[k].iter().map(|p| p.mag()).sum();
            length * self.search[k].width()
        };
        let (ra, rb) = (reach(0), reach(1));
        if ra.is_finite() && rb.is_finite() && (ra > 0.0 || rb > 0.0) {
            return usize::from(rb > ra);
        }
        let relative = |k: usize| self.search[k].width() / face[k].width();
        usize::from(relative(1) > relative(0))
    }
}

/// Where a ray is within `bounds`: the t it enters and leaves them at;
/// None where it misses them. Bounds that are not finite hold every t.
pub fn span(bounds: &[Interval; 3], ray: &Ray) -> Option<(f64, f64)> {
    let (mut enter, mut leave) = (f64::NEG_INFINITY, f64::INFINITY);
    for (k, bound) in bounds.iter().enumerate() {
        let (lo, hi) = (bound.lo, bound.hi);
        if !(lo.is_finite() && hi.is_finite()) {
            continue;
        }
        let (o, d) = (ray.origin[k], ray.dir[k]);
        if d == 0.0 {
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((lo - o) / d, (hi - o) / d);
        enter = enter.max(t0.min(t1));
        leave = leave.min(t0.max(t1));
    }
    (enter <= leave).then_some((enter, leave))
}

/// p · v for a point p and an interval vector v.
pub fn dot(p: DVec3, v: [Interval; 3]) -> Interval {
    Interval::point(p.x) * v[0] + Interval::point(p.y) * v[1] + Interval::point(p.z) * v[2]
}

/// One box of the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The box of (a, b), a part of the face's rectangle.
    pub ab: [Range; 2],
    /// How many times it was halved along a and b.
    pub levels: [u32; 2],
    /// The surface's bounds over it.
    pub patch: Patch,
    /// The first of its two halves (the second follows it); None for a leaf.
    pub children: Option<u32>,
    /// The bounds of every leaf below it together (a leaf's own), within
    /// its own: they hold the surface over the node's box, far tighter
    /// than its own bounds alone, which are over its box widened by
    /// `INFLATION` (a quarter of its width each side, where a leaf's
    /// margin is a quarter of the leaf's). A ray that misses them meets the
    /// surface nowhere in the node's box.
    pub hull: [Interval; 3],
    /// A leaf whose bounds are sound and whose spread is at most
    /// `MAX_SPREAD`.
    pub certain: bool,
}

/// The enclosure tree of one surface; node 0 is the whole rectangle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnclosureTree {
    /// The boxes, each node's halves after it.
    pub nodes: Vec<Node>,
}

impl EnclosureTree {
    /// Splits `surface`'s rectangle until every box is certain or at the
    /// floor (`MAX_LEVEL` halvings a side, `MAX_NODES` in all), breadth
    /// first so that a spent budget leaves boxes of even size.
    pub fn of(surface: &Surface) -> EnclosureTree {
        let face = surface.map.ranges;
        let mut scratch = Vec::new();
        let mut nodes = vec![make_node(surface, face, [0, 0], &mut scratch)];
        let mut next = 0;
        while next < nodes.len() {
            let index = next;
            next += 1;
            if nodes[index].certain || nodes.len() + 2 > MAX_NODES {
                continue;
            }
            let Some(halves) = best_halves(surface, &nodes[index], &mut scratch) else {
                continue;
            };
            nodes[index].children = Some(nodes.len() as u32);
            nodes.extend(halves);
        }
        // Halves follow their node: the hulls from the leaves up, each
        // within the node's own bounds too (both hold the surface over the
        // node's box; a leaf's margin past it is another leaf's box).
        for index in (0..nodes.len()).rev() {
            if let Some(first) = nodes[index].children {
                let [low, high] = [first, first + 1].map(|c| nodes[c as usize].hull);
                let own = nodes[index].patch.bounds;
                nodes[index].hull = std::array::from_fn(|k| low[k].hull(high[k]).intersect(own[k]));
            }
        }
        EnclosureTree { nodes }
    }

    /// The leaves that are not certain (their rays are subdivided).
    pub fn uncertain(&self) -> usize {
        self.nodes
            .iter()
            .filter(|n| n.children.is_none() && !n.certain)
            .count()
    }

    /// The whole surface's bounds (the root's).
    pub fn bounds(&self) -> Option<&Patch> {
        self.nodes.first().map(|n| &n.patch)
    }
}

fn make_node(
    surface: &Surface,
    ab: [Range; 2],
    levels: [u32; 2],
    scratch: &mut Vec<Interval>,
) -> Node {
    let patch = Patch::over(surface, ab, scratch);
    Node {
        ab,
        levels,
        certain: patch.spread() <= MAX_SPREAD,
        hull: patch.bounds,
        patch,
        children: None,
    }
}

/// `node`'s two halves along the better axis, or None where splitting
/// would not help. An axis helps where one of its halves is certain or
/// spreads clearly less than `node` (by `HELPFUL`): near a collapsed edge
/// (an apex, a pole of the parametrisation) the spread is the same at
/// every scale along the edge, so only halving across it helps, and once
/// that is at the floor the leaf stays uncertain (its rays are subdivided
/// by the search) instead of spending the budget along the edge. Of two
/// helpful axes the one with more certain halves wins, then the smaller
/// sum of spreads. Where `node`'s bounds are not sound (a pole, an
/// undefined part) every halving helps, and where neither half is sound
/// either, the less halved axis is taken, so that the part is closed in on
/// from both sides.
fn best_halves(surface: &Surface, node: &Node, scratch: &mut Vec<Interval>) -> Option<[Node; 2]> {
    let spread = node.patch.spread();
    let mut best: Option<(u32, (usize, f64), [Node; 2])> = None;
    for axis in [0, 1] {
        if node.levels[axis] >= MAX_LEVEL {
            continue;
        }
        let mut levels = node.levels;
        levels[axis] += 1;
        let halves = halves(node.ab, axis).map(|half| make_node(surface, half, levels, scratch));
        let spreads = halves.each_ref().map(|h| h.patch.spread());
        let certain = halves.iter().filter(|h| h.certain).count();
        let least = spreads[0].min(spreads[1]);
        let coarse = node.levels[axis] < COARSE;
        if !coarse && spread.is_finite() && certain == 0 && least > HELPFUL * spread {
            continue;
        }
        // Lower is better: more certain halves, then the smaller sum, then
        // (both unsound) the less halved axis.
        let score = (2 - certain, spreads[0] + spreads[1]);
        let tie = node.levels[axis];
        let better = match &best {
            None => true,
            Some((best_tie, best_score, _)) => {
                score.0 < best_score.0
                    || (score.0 == best_score.0 && score.1 < best_score.1)
                    || (score == *best_score && tie < *best_tie)
            }
        };
        if better {
            best = Some((tie, score, halves));
        }
    }
    best.map(|(_, _, halves)| halves)
}

/// The two halves of `ab` along `axis`.
pub fn halves(ab: [Range; 2], axis: usize) -> [[Range; 2]; 2] {
    let r = ab[axis];
    let mid = r.lerp(0.5);
    let mut low = ab;
    let mut high = ab;
    low[axis] = Range { lo: r.lo, hi: mid };
    high[axis] = Range { lo: mid, hi: r.hi };
    [low, high]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::BoundaryPlan;
    use crate::solid::Solid;

    /// Samples a side of every leaf takes, its edges included: ten times
    /// denser than the tree.
    const SAMPLES: usize = 11;

    fn all_solids() -> Vec<(String, Solid)> {
        let examples = crate::example_solids()
            .into_iter()
            .map(|(path, solid)| (path.display().to_string(), solid));
        let hard = crate::hard_solids()
            .into_iter()
            .map(|(what, solid)| (what.to_string(), solid));
        examples.chain(hard).collect()
    }

    /// Whether `x` lies in `bounds`, up to the rounding of the plain f64
    /// evaluation that gave it (a few ulps of its size); the bounds
    /// themselves are outward rounded.
    fn holds(bounds: &[Interval; 3], x: DVec3) -> bool {
        (0..3).all(|k| {
            let slack = 1e-12 * x[k].abs().max(1.0);
            // Nothing known holds everything, as `span` reads it.
            !bounds[k].is_known() || (x[k] >= bounds[k].lo - slack && x[k] <= bounds[k].hi + slack)
        })
    }

    /// The guarantee the search rests on (no root missed): every point of
    /// every surface over a node's box lies in the node's bounds, and in
    /// its hull (the walk down the tree culls by the hulls). Checked
    /// against the surface's plain f64 evaluation (the point tape, not the
    /// interval one) at every point of a grid ten times finer than the
    /// leaves, against the leaf and each of its ancestors, for the examples
    /// and the solids that defeat sampling (poles, infinite slopes, parts
    /// undefined, waves, far from the origin). Points where M is undefined
    /// are no part of the surface and are skipped; the tree must cover the
    /// whole rectangle (every point has a leaf), which is checked too.
    #[test]
    fn every_point_of_a_surface_lies_in_its_nodes_bounds() {
        let mut checked = 0usize;
        for (name, solid) in all_solids() {
            let plan = BoundaryPlan::of(&solid);
            for surface in &plan.surfaces {
                let nodes = &surface.tree.nodes;
                let mut parent = vec![usize::MAX; nodes.len()];
                for (i, node) in nodes.iter().enumerate() {
                    if let Some(first) = node.children {
                        parent[first as usize] = i;
                        parent[first as usize + 1] = i;
                    }
                }
                let mut area = 0.0;
                let mut scratch = Vec::new();
                for (leaf, node) in nodes.iter().enumerate() {
                    if node.children.is_some() {
                        continue;
                    }
                    area += node.ab[0].width() * node.ab[1].width();
                    for i in 0..SAMPLES {
                        for j in 0..SAMPLES {
                            let a = node.ab[0].lerp(i as f64 / (SAMPLES - 1) as f64);
                            let b = node.ab[1].lerp(j as f64 / (SAMPLES - 1) as f64);
                            let x = surface.point(a, b, &mut scratch);
                            if !x.is_finite() {
                                continue;
                            }
                            checked += 1;
                            let mut at = leaf;
                            while at != usize::MAX {
                                let node = &nodes[at];
                                assert!(
                                    holds(&node.patch.bounds, x) && holds(&node.hull, x),
                                    "{name}, {:?}: M({a}, {b}) = {x} outside node {at}'s bounds {:?} or hull {:?}",
                                    surface.face,
                                    node.patch.bounds,
                                    node.hull
                                );
                                at = parent[at];
                            }
                        }
                    }
                }
                if !nodes.is_empty() {
                    let face = surface.map.ranges;
                    let whole = face[0].width() * face[1].width();
                    assert!(
                        (area - whole).abs() <= 1e-9 * whole,
                        "{name}, {:?}: the leaves cover {area} of {whole}",
                        surface.face
                    );
                }
            }
        }
        assert!(checked > 1_000_000, "only {checked} points checked");
    }

    /// The tree stays within its budget and is certain where the surface is
    /// smooth: a plane face's parallelogram (the hexahedron's bilinear faces
    /// are nearly so) needs few nodes and no uncertain leaf.
    #[test]
    fn a_smooth_face_is_certain_in_few_nodes() {
        for (name, solid) in all_solids() {
            for surface in &BoundaryPlan::of(&solid).surfaces {
                assert!(surface.tree.nodes.len() <= MAX_NODES, "{name}");
            }
        }
        let cube = crate::check_source("M = (u, v, w)").unwrap().solid;
        for surface in &BoundaryPlan::of(&cube).surfaces {
            assert_eq!(surface.tree.nodes.len(), 1, "{:?}", surface.face);
            assert_eq!(surface.tree.uncertain(), 0);
        }
    }
}
