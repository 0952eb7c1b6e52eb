//! Where a point of space comes from: parameters (u, v, w) in range with
//! M(u, v, w) = x, by Newton's method with the exact Jacobian. `intersect`
//! decides membership with it; the check finds overlaps with it (a point
//! with two preimages far apart: the map covers part of its image twice).

use crate::expr::Tape;
use crate::geom::{solve3, DMat3, DVec3, Range};

/// Newton steps from one start, at most.
const MAX_STEPS: usize = 60;

/// M and its Jacobian over the parameter box, for solving M(p) = x.
pub struct Preimages {
    /// M, then ∂M/∂u, ∂M/∂v, ∂M/∂w.
    tape: Tape,
    ranges: [Range; 3],
}

impl Preimages {
    /// Over `ranges`, with `tape` computing M and its three partials (the
    /// solid's `point_and_jacobian`).
    pub fn new(tape: Tape, ranges: [Range; 3]) -> Preimages {
        Preimages { tape, ranges }
    }

    /// Newton from `start` towards M = x, each step kept inside the
    /// parameter box and shortened until the residual falls, so that no
    /// iterate leaves the domain the solid is defined on (acos(w) past
    /// w = 1). Converged where |M − x| is within 1e-10 of the size of x,
    /// whatever the ranges' widths.
    pub fn from(&self, start: [f64; 3], x: DVec3, scratch: &mut Vec<f64>) -> Option<[f64; 3]> {
        let mut out = [0.0; 12];
        let tolerance = 1e-10 * (1.0 + x.length());
        let clamp = |params: [f64; 3]| {
            [0, 1, 2].map(|k| params[k].clamp(self.ranges[k].lo, self.ranges[k].hi))
        };
        let mut params = start;
        self.tape.eval_into(params, scratch, &mut out);
        let mut residual = (column(&out, 0) - x).length();
        for _ in 0..MAX_STEPS {
            if residual <= tolerance {
                return Some(params);
            }
            let f = column(&out, 0) - x;
            let cols = [column(&out, 1), column(&out, 2), column(&out, 3)];
            // Where J is singular (on a polar axis, at an apex) the damped
            // least-squares step still moves towards x.
            let step = solve3(cols, -f).or_else(|| damped_step(cols, f))?;
            // Halve the step until the residual falls (or give up).
            let mut scale = 1.0;
            let (next, r) = loop {
                let next = clamp([0, 1, 2].map(|k| params[k] + scale * step[k]));
                self.tape.eval_into(next, scratch, &mut out);
                let r = (column(&out, 0) - x).length();
                if r < residual {
                    break (next, r);
                }
                scale *= 0.5;
                if scale < 1e-6 {
                    return None;
                }
            };
            params = next;
            residual = r;
        }
        (residual <= tolerance).then_some(params)
    }

    /// The starts of an n³ grid over the box, at the middles of its cells.
    pub fn starts(&self, n: usize) -> impl Iterator<Item = [f64; 3]> + '_ {
        (0..n * n * n).map(move |s| {
            let idx = [s % n, (s / n) % n, s / (n * n)];
            [0, 1, 2].map(|k| self.ranges[k].lerp((idx[k] as f64 + 0.5) / n as f64))
        })
    }

    /// The ranges of u, v, w.
    pub fn ranges(&self) -> [Range; 3] {
        self.ranges
    }
}

/// The Levenberg–Marquardt step −(JᵀJ + λI)⁻¹ Jᵀ f for a singular J, λ a
/// millionth of JᵀJ's trace.
pub fn damped_step(cols: [DVec3; 3], f: DVec3) -> Option<DVec3> {
    let j = DMat3::from_cols(cols[0], cols[1], cols[2]);
    let normal = j.transpose() * j;
    let lambda = 1e-6 * (normal.x_axis.x + normal.y_axis.y + normal.z_axis.z);
    if !(lambda > 0.0 && lambda.is_finite()) {
        return None;
    }
    let damped = normal + DMat3::from_diagonal(DVec3::splat(lambda));
    let step = -(damped.inverse() * (j.transpose() * f));
    step.is_finite().then_some(step)
}

/// The `k`-th vector of a tape's outputs (three values each).
pub fn column(out: &[f64], k: usize) -> DVec3 {
    DVec3::from_slice(&out[3 * k..3 * k + 3])
}

/// Two parameter points far apart that M sends to one point: where the map
/// covers part of its image twice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overlap {
    /// One preimage (a sample of the box).
    pub first: [f64; 3],
    /// Another, inside the box and far from the first.
    pub second: [f64; 3],
    /// The point both map to.
    pub point: DVec3,
}

/// Samples a side of the box whose images are solved for again.
const OVERLAP_SAMPLES: usize = 5;
/// Samples farther out than this many times the typical one are left out.
const OUTLIER: f64 = 1e3;
/// Newton starts a side for each sample.
const OVERLAP_STARTS: usize = 3;
/// Two preimages are one where they lie within this fraction of every
/// range of each other.
const SAME_PREIMAGE: f64 = 1e-3;
/// A preimage this fraction of a range from its end, or nearer, is on the
/// box's face: a seam's two faces map to one point set, and that is no
/// overlap.
const ON_FACE: f64 = 1e-6;

/// A point of the image with two preimages far apart inside the box, if
/// one is found: the images of an interior grid of samples, each solved
/// for again from a grid of starts. Points on the faces are not counted
/// (a seam, an axis, an apex map many parameters to one point and still
/// cover no volume twice). A sample-based search: an overlap smaller than
/// the samples' spacing can go unseen.
pub fn overlap(preimages: &Preimages, point: &Tape) -> Option<Overlap> {
    let ranges = preimages.ranges();
    let (mut scratch, mut out) = (Vec::new(), [0.0; 3]);
    let relative = |p: [f64; 3], q: [f64; 3]| {
        (0..3)
            .map(|k| (p[k] - q[k]).abs() / ranges[k].width())
            .fold(0.0, f64::max)
    };
    let interior = |p: [f64; 3]| {
        (0..3).all(|k| {
            let margin = ON_FACE * ranges[k].width();
            p[k] > ranges[k].lo + margin && p[k] < ranges[k].hi - margin
        })
    };
    let samples: Vec<([f64; 3], DVec3)> = preimages
        .starts(OVERLAP_SAMPLES)
        .map(|first| {
            point.eval_into(first, &mut scratch, &mut out);
            (first, DVec3::from(out))
        })
        .filter(|(_, x)| x.is_finite())
        .collect();
    // A sample beside a pole (tan(pi*w) at w = 1/2 is 1.6e16) is solved to
    // a tolerance relative to its size that many points meet: only samples
    // within reach of the solid's typical size (their median) count.
    let mut sizes: Vec<f64> = samples.iter().map(|(_, x)| x.length()).collect();
    sizes.sort_by(f64::total_cmp);
    let typical = 1.0 + sizes.get(sizes.len() / 2).copied().unwrap_or(0.0);
    for &(first, x) in samples
        .iter()
        .filter(|(_, x)| x.length() <= OUTLIER * typical)
    {
        for start in preimages.starts(OVERLAP_STARTS) {
            let Some(second) = preimages.from(start, x, &mut scratch) else {
                continue;
            };
            if interior(second) && relative(first, second) > SAME_PREIMAGE {
                return Some(Overlap {
                    first,
                    second,
                    point: x,
                });
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn overlap_of(source: &str) -> Option<Overlap> {
        let solid = crate::check_source(source).unwrap().solid;
        let tape = Tape::new(solid.graph(), &solid.point_and_jacobian());
        overlap(&Preimages::new(tape, solid.ranges()), &solid.point_tape())
    }

    /// Maps that cover part of their image twice, with det J of one sign
    /// (two turns of an angle) and through a collapse (a radius through
    /// zero), are found, with two preimages that M sends to one point; the
    /// examples (a full turn's seam, the ball's axis and centre, folded
    /// maps aside, which W0002 speaks for) and the unit cube are not.
    #[test]
    fn overlaps_are_found_and_seams_are_not() {
        for source in [
            "param v in [0, 4*pi]\nM = ((1 + u)*cos(v), (1 + u)*sin(v), w)",
            "param u in [-1, 1]\nM = (u*cos(2*pi*v), u*sin(2*pi*v), w)",
        ] {
            let found = overlap_of(source).unwrap_or_else(|| panic!("{source}: no overlap"));
            let solid = crate::check_source(source).unwrap().solid;
            let tape = solid.point_tape();
            let [a, b] = [found.first, found.second].map(|p| DVec3::from_slice(&tape.eval(p)));
            assert!(a.distance(b) < 1e-8, "{source}: {found:?}");
        }
        for (path, solid) in crate::example_solids() {
            if solid.folds().fold.is_some() {
                continue;
            }
            let tape = Tape::new(solid.graph(), &solid.point_and_jacobian());
            let found = overlap(&Preimages::new(tape, solid.ranges()), &solid.point_tape());
            assert_eq!(found, None, "{}", path.display());
        }
        assert_eq!(overlap_of("M = (u, v, w)"), None);
    }
}
