//! Where the map folds: the sign of det J = det ∂M/∂(u, v, w) over the
//! parameter box, by interval arithmetic on a subdivision of the box.
//!
//! What it guarantees: every box it calls positive (negative) has det J > 0
//! (< 0) at every point, up to the f64 rounding the intervals are widened
//! for; a box it calls non-negative has det J ≥ 0 there. So where det J
//! takes both signs (a fold: the image's boundary includes the surface
//! det J = 0, and faces may lie inside the solid), the sign change lies in
//! the undecided boxes. A fold is reported only when both signs are
//! witnessed at points (certain) and, in a finest box whose corners show
//! both, the zero set is crossed as a fold crosses it: J's kernel runs
//! across the zero set, not within it as where a map collapses a surface to
//! a line (tested at the box's sample nearest the zero set, with ∇ det J
//! by central differences). A box whose bound reaches 0 within rounding
//! is looked into too, and a corner within rounding of 0 counts for both
//! signs there (not as a witness), so a fold along a subdivision line
//! (cos(πu) at u = 1/2) is found all along it. Undecided boxes are split into
//! eight down to [`FINEST`] of each range (fewer for a large solid: the
//! interval operations are bounded); a fold whose opposite-signed region is
//! smaller than the finest boxes and misses their centres and corners can go
//! unseen, and the share of the box left undecided is reported.

use crate::expr::interval::Interval;
use crate::expr::Tape;
use crate::expr::{Graph, Vec3};
use crate::geom::Range;
use crate::geom::{DMat3, DVec3};

/// The finest boxes are this fraction of each parameter's range.
pub const FINEST: f64 = 1.0 / 32.0;
/// At most this many boxes are evaluated (bounding the check's time)...
const MAX_BOXES: usize = 40_000;
/// ... and at most this many interval operations in all: a large solid
/// gets fewer, coarser boxes (and more of its box left undecided).
const MAX_OPERATIONS: usize = 20_000_000;

/// A box of parameters: a range of u, v and w.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamBox(pub [Range; 3]);

impl ParamBox {
    /// u, v, w at its centre.
    pub fn centre(&self) -> [f64; 3] {
        self.at([0.5; 3])
    }

    /// u, v, w at the fractions `s` of its ranges.
    pub fn at(&self, s: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| self.0[k].lerp(s[k]))
    }

    /// The box as intervals, exactly (its ends are the values; widening
    /// them would put sqrt(u) at u = 0 outside its domain).
    pub fn intervals(&self) -> [Interval; 3] {
        self.0.map(|r| Interval::exact(r.lo, r.hi))
    }

    /// Its eight halves along every parameter.
    pub fn eighths(&self) -> impl Iterator<Item = ParamBox> + '_ {
        (0..8).map(move |k| {
            ParamBox(std::array::from_fn(|axis| {
                let r = self.0[axis];
                let mid = r.lerp(0.5);
                if (k >> axis) & 1 == 0 {
                    Range { lo: r.lo, hi: mid }
                } else {
                    Range { lo: mid, hi: r.hi }
                }
            }))
        })
    }

    /// The smallest box holding both.
    fn join(self, o: ParamBox) -> ParamBox {
        ParamBox(std::array::from_fn(|k| Range {
            lo: self.0[k].lo.min(o.0[k].lo),
            hi: self.0[k].hi.max(o.0[k].hi),
        }))
    }
}

/// What the analysis found.
#[derive(Clone, Debug, PartialEq)]
pub struct FoldAnalysis {
    /// The least and greatest det J at the points sampled (box centres);
    /// None when no sample was finite.
    pub sampled: Option<(f64, f64)>,
    /// det J's range over the whole box in interval arithmetic (wider than
    /// the true range).
    pub bound: Interval,
    /// Where det J changes sign, when it was witnessed at points of both
    /// signs: the smallest box holding the finest undecided boxes whose
    /// corners show both signs (or, when none does, all undecided boxes).
    pub fold: Option<ParamBox>,
    /// The share of the parameter box whose sign was not decided.
    pub undecided: f64,
}

impl FoldAnalysis {
    /// Analyses det J, the determinant of `jacobian` (∂M/∂u, ∂M/∂v, ∂M/∂w
    /// in `graph`), over the parameter box `ranges`.
    pub fn of(graph: &Graph, jacobian: &[Vec3; 3], ranges: [Range; 3]) -> FoldAnalysis {
        let tape = Tape::new(graph, &jacobian.concat());
        let (mut scratch, mut intervals) = (Vec::new(), [Interval::UNKNOWN; 9]);
        let (mut points, mut values) = (Vec::new(), [0.0; 9]);
        let whole = ParamBox(ranges);
        let det_at = |at: [f64; 3], points: &mut Vec<f64>, values: &mut [f64; 9]| {
            tape.eval_into(at, points, values);
            determinant(values)
        };
        let mut bound = None;
        let (mut positive, mut negative) = (false, false);
        let mut sampled: Option<(f64, f64)> = None;
        // The finest undecided boxes, and those of them whose corners and
        // centre show both signs (where the fold surface passes).
        let mut undecided_region: Option<ParamBox> = None;
        let mut crossing_region: Option<ParamBox> = None;
        let mut undecided = 0.0;
        // (box, its share of the whole box, depth)
        let mut queue = vec![(whole, 1.0, 0u32)];
        let mut evaluated = 0;
        let max_boxes = (MAX_OPERATIONS / tape.len().max(1)).clamp(64, MAX_BOXES);
        let finest_depth = (1.0 / FINEST).log2().round() as u32;
        while let Some((cell, share, depth)) = queue.pop() {
            evaluated += 1;
            tape.eval_intervals(cell.intervals(), &mut scratch, &mut intervals);
            let det = interval_determinant(&intervals);
            if depth == 0 {
                bound = Some(det);
            }
            let d = det_at(cell.centre(), &mut points, &mut values);
            if d.is_finite() {
                positive |= d > 0.0;
                negative |= d < 0.0;
                sampled = Some(sampled.map_or((d, d), |(lo, hi)| (lo.min(d), hi.max(d))));
            }
            // A bound that reaches 0 within rounding (cos(pi/2) at a side)
            // may meet a box of the other sign there: looked into like a
            // straddling one, so that a fold on a subdivision line is found
            // all along it.
            let touches = det.lo.abs().min(det.hi.abs()) <= 1e-9 * det.lo.abs().max(det.hi.abs());
            let straddles =
                !det.is_known() || det.partial || (det.lo < 0.0 && det.hi > 0.0) || touches;
            if !straddles {
                positive |= det.lo > 0.0;
                negative |= det.hi < 0.0;
                continue;
            }
            if depth < finest_depth && evaluated + queue.len() + 8 <= max_boxes {
                queue.extend(cell.eighths().map(|c| (c, share / 8.0, depth + 1)));
            } else {
                undecided += share;
                undecided_region = Some(undecided_region.map_or(cell, |r| r.join(cell)));
                let corners = (0..8).map(|k| {
                    let corner = std::array::from_fn(|axis| {
                        let r = cell.0[axis];
                        if (k >> axis) & 1 == 0 {
                            r.lo
                        } else {
                            r.hi
                        }
                    });
                    (corner, det_at(corner, &mut points, &mut values))
                });
                let samples: Vec<([f64; 3], f64)> = corners
                    .chain([(cell.centre(), d)])
                    .filter(|(_, x)| x.is_finite())
                    .collect();
                let values: Vec<f64> = samples.iter().map(|(_, x)| *x).collect();
                // Where J's kernel is tested: the sample nearest the zero set
                // (J is far from singular at a centre the fold passes at a
                // side, and its longest adjugate column says nothing there).
                let nearest = samples
                    .iter()
                    .min_by(|p, q| p.1.abs().total_cmp(&q.1.abs()))
                    .map_or(cell.centre(), |(at, _)| *at);
                // A value within rounding of 0 (cos(pi/2)) touches the zero
                // set: the sign change may lie on the box's side, and the
                // box beyond it shows the other sign, so both are the
                // region; only values clear of 0 witness a sign.
                let scale = values.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let zero = 1e-9 * scale;
                let below = values.iter().any(|&x| x < zero);
                let above = values.iter().any(|&x| x > -zero);
                let witnessed =
                    values.iter().any(|&x| x < -zero) && values.iter().any(|&x| x > zero);
                let mut jacobian = |at: [f64; 3]| {
                    let mut j = [0.0; 9];
                    tape.eval_into(at, &mut points, &mut j);
                    j
                };
                if below && above && scale > 0.0 && transverse(nearest, &cell, whole, &mut jacobian)
                {
                    if witnessed {
                        positive = true;
                        negative = true;
                    }
                    crossing_region = Some(crossing_region.map_or(cell, |r| r.join(cell)));
                }
            }
        }
        FoldAnalysis {
            sampled,
            bound: bound.unwrap_or(Interval::UNKNOWN),
            fold: crossing_region.filter(|_| positive && negative),
            undecided,
        }
    }
}

/// Whether det J's zero set crosses `cell` as a fold does: the kernel of J
/// at `c`, the cell's sample nearest the zero set (J's near-null
/// direction, the longest column of its adjugate: J · adj J = det J · I),
/// runs across the zero set, along ∇ det J (central differences a quarter
/// of the cell's width either side), not within it. Where the map collapses a surface to a line (a
/// signed radius through the axis: det J = u changes sign, but M is
/// one-to-one) the kernel lies in the zero set and nothing folds. Both are
/// compared in the parameter box's unit coordinates. `jacobian` gives J's
/// columns at a point.
fn transverse(
    c: [f64; 3],
    cell: &ParamBox,
    whole: ParamBox,
    jacobian: &mut impl FnMut([f64; 3]) -> [f64; 9],
) -> bool {
    let widths = whole.0.map(|r| r.width());
    let mut gradient = DVec3::ZERO;
    for k in 0..3 {
        let h = 0.25 * cell.0[k].width();
        let (mut up, mut down) = (c, c);
        up[k] += h;
        down[k] -= h;
        let change = determinant(&jacobian(up)) - determinant(&jacobian(down));
        gradient[k] = change / (2.0 * h) * widths[k];
    }
    let j = jacobian(c);
    let [a, b, d] = [0, 3, 6].map(|i| DVec3::from_slice(&j[i..i + 3]));
    // The adjugate's rows are b × d, d × a, a × b; its columns are the
    // candidates for the kernel.
    let rows = [b.cross(d), d.cross(a), a.cross(b)];
    let kernel = (0..3)
        .map(|k| DVec3::new(rows[0][k], rows[1][k], rows[2][k]))
        .max_by(|x, y| x.length().total_cmp(&y.length()))
        .unwrap_or(DVec3::ZERO);
    let kernel = kernel / DVec3::from(widths);
    let (g, n) = (gradient.length(), kernel.length());
    // Where either is not known, stay on the side of reporting.
    !(g > 0.0 && n > 0.0 && g.is_finite() && n.is_finite())
        || gradient.dot(kernel).abs() >= 0.1 * g * n
}

/// det of the Jacobian from its columns ∂M/∂u, ∂M/∂v, ∂M/∂w (nine values,
/// column after column).
fn determinant(j: &[f64; 9]) -> f64 {
    DMat3::from_cols(
        DVec3::from_slice(&j[0..3]),
        DVec3::from_slice(&j[3..6]),
        DVec3::from_slice(&j[6..9]),
    )
    .determinant()
}

/// The same determinant in interval arithmetic (a ∙ (b × c)).
fn interval_determinant(j: &[Interval; 9]) -> Interval {
    let (a, b, c) = (&j[0..3], &j[3..6], &j[6..9]);
    let cross = |i: usize, k: usize| b[i] * c[k] - b[k] * c[i];
    a[0] * cross(1, 2) + a[1] * cross(2, 0) + a[2] * cross(0, 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn analyse(source: &str) -> FoldAnalysis {
        crate::check_source(source).unwrap().solid.folds().clone()
    }

    #[test]
    fn a_slab_traced_twice_folds_at_its_middle() {
        let a = analyse("M = (sin(pi*u), v, w)");
        let fold = a.fold.expect("it folds");
        let [u, v, w] = fold.0;
        assert!(
            u.lo <= 0.5 && u.hi >= 0.5 && u.hi - u.lo <= 2.0 * FINEST,
            "{u:?}"
        );
        assert_eq!((v.lo, v.hi, w.lo, w.hi), (0.0, 1.0, 0.0, 1.0));
    }

    /// A fold on a subdivision line (u = 1/2, where cos(πu) is 6e-17 in
    /// f64): found all along it, not only where rounding happened to give
    /// the finest boxes both signs (a new user's arc lost its end cap).
    #[test]
    fn a_fold_on_a_subdivision_line_is_found_all_along_it() {
        let a = analyse("a = pi*sin(pi*u)\nM = ((2 + v)*cos(a), (2 + v)*sin(a), w)");
        let [u, v, w] = a.fold.expect("it folds").0;
        assert!(u.lo <= 0.5 && u.hi >= 0.5, "{u:?}");
        assert_eq!((v.lo, v.hi, w.lo, w.hi), (0.0, 1.0, 0.0, 1.0));
    }

    #[test]
    fn an_overshooting_tube_folds_where_its_radius_turns() {
        let a = analyse("param v in [0, 2*pi]\nr = u*(4 - 3*u)\nM = (r*cos(v), r*sin(v), w)");
        let [u, _, _] = a.fold.expect("it folds").0;
        assert!(
            u.lo <= 2.0 / 3.0 && u.hi >= 2.0 / 3.0 && u.hi - u.lo <= 2.0 * FINEST,
            "{u:?}"
        );
    }

    /// det J is zero on faces (the ball's centre and axis, a cone's apex)
    /// without changing sign: no fold.
    #[test]
    fn solids_that_do_not_fold_are_not_called_folded() {
        for source in [
            "M = (u, v, w)",
            "param v in [0, pi]\nparam w in [0, 2*pi]\nM = (u*sin(v)*cos(w), u*sin(v)*sin(w), u*cos(v))",
            "param v in [0, 2*pi]\nM = (u*~w*cos(v), u*~w*sin(v), w)",
            "A = (0, 0, 0)\nB = (3, 5, 0)\nC = (8, 3, 0)\nD = (4, 2, 7)\nM = A*u*v*~w + B*~v*~w + C*~u*v*~w + D*w",
        ] {
            let a = analyse(source);
            assert_eq!(a.fold, None, "{source}");
        }
        let unit = analyse("M = (u, v, w)");
        assert_eq!(unit.undecided, 0.0);
        assert!(unit.bound.lo <= 1.0 && unit.bound.hi >= 1.0);
    }

    /// A signed radius through the axis: det J = u changes sign at u = 0,
    /// where M collapses the plane u = 0 to a line, but M covers the
    /// cylinder once: no fold.
    #[test]
    fn a_collapse_is_not_a_fold() {
        let a = analyse("param u in [-1, 1]\nparam v in [0, pi]\nM = (u*cos(v), u*sin(v), w)");
        assert_eq!(a.fold, None);
    }

    #[test]
    fn nan_regions_do_not_break_the_analysis() {
        let a = analyse("M = (u, v, w + sqrt(u - 0.5))");
        assert_eq!(a.fold, None);
    }
}
