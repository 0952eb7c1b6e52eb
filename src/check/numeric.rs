//! Whether the shaders' 32-bit floats can hold and resolve a solid. The
//! renderers' shaders compute in f32; a solid whose values leave its range
//! would come out as infinities (or fail to compile), and one too small for
//! where it lies would come out as a coarse, wrong picture. Both are the
//! user's to fix, so each is a located error, found by sampling M on the
//! grid that the bounds are sampled on.

use crate::diagnostic::{Code, Diagnostic, Span};
use crate::expr::interval::Interval;
use crate::expr::{Graph, NodeId, Tape, Vec3};
use crate::geom::DMat3;
use crate::solid::{Range, BOUNDS_SAMPLES};
use crate::tuning::exact_method::EDGE_TOLERANCE;

/// The largest coordinate a solid may reach: squared distances and dot
/// products of positions (the ray caster's sphere tests) stay inside f32.
pub const MAX_COORDINATE: f64 = 1e18;

/// The relative spacing of f32 values (2^-23).
const F32_SPACING: f64 = f32::EPSILON as f64;

/// The smallest feature that must be resolved, as a fraction of the
/// solid's thinnest extent: the f32 spacing where the solid and the camera
/// lie may be no coarser (the camera sits 2.5 bounding radii out).
const RESOLVED_FRACTION: f64 = 1e-2;

/// The errors for M (written at `span`) over `ranges`: a value of M or of a
/// step computing it beyond f32, a coordinate past [`MAX_COORDINATE`], M
/// a number nowhere (E0027: no volume), or a solid thinner than f32
/// resolves where it lies; and the warning (W0003) where M is infinite at
/// a sample or grows without bound between them (`interval_pole`).
pub fn check_point(
    graph: &Graph,
    point: &Vec3,
    ranges: &[Range; 3],
    span: &Span,
) -> Vec<Diagnostic> {
    let tape = Tape::new(graph, point);
    let (mut scratch, mut out) = (Vec::new(), [0.0; 3]);
    let (mut min, mut max) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    let mut largest = 0.0f64;
    // Each finite sample's largest |coordinate|: their median is the
    // solid's typical size, which one sample beside a pole cannot inflate.
    let mut sizes = Vec::new();
    let mut pole = None;
    for at in grid(ranges, BOUNDS_SAMPLES) {
        tape.eval_into(at, &mut scratch, &mut out);
        // Every step of the computation, not only M: exp(100*u)*0 is fine
        // in f64 and infinity times zero in f32.
        // A step past f64 itself is infinite: an overflow, not a pole.
        let overflow = tape.overflowed(&scratch).then_some(f64::INFINITY);
        if let Some(step) = scratch
            .iter()
            .find(|x| x.is_finite() && x.abs() > f32::MAX as f64)
            .or(overflow.as_ref())
        {
            return vec![out_of_range(
                span,
                at,
                *step,
                "a value computed in `M`",
                f32::MAX as f64,
            )];
        }
        if let Some(c) = out
            .iter()
            .find(|c| c.is_finite() && c.abs() > MAX_COORDINATE)
        {
            return vec![out_of_range(
                span,
                at,
                *c,
                "a coordinate of `M`",
                MAX_COORDINATE,
            )];
        }
        if let Some(k) = out.iter().position(|c| c.is_infinite()) {
            pole = pole.or(Some((at, k, out[k])));
        }
        if out.iter().all(|c| c.is_finite()) {
            for k in 0..3 {
                min[k] = min[k].min(out[k]);
                max[k] = max[k].max(out[k]);
                largest = largest.max(out[k].abs());
            }
            sizes.push(out.iter().fold(0.0f64, |m, c| m.max(c.abs())));
        }
    }
    if min.iter().any(|m| !m.is_finite()) {
        // Not a point of M is a number: there is nothing to draw or
        // measure (a grid point where M is undefined is skipped, but not
        // every one).
        return vec![Diagnostic::new(Code::NoVolume, "the solid has no volume")
            .with_primary(
                span.clone(),
                "M is not a number anywhere in the parameter box (sampled)",
            )
            .with_help(
                "a square root or logarithm of a negative number, or a division by zero, \
                 everywhere: check what M computes against the parameters' ranges",
            )];
    }
    // Between the samples too: a pole the grid steps over (w = 0.61), or
    // one a sample lands on in rounding (tan(pi*w) at w = 1/2 is 1.6e16,
    // not infinity).
    sizes.sort_by(f64::total_cmp);
    let typical = sizes.get(sizes.len() / 2).copied().unwrap_or(0.0);
    let pole = pole.or_else(|| interval_pole(&tape, ranges, 1.0 + typical));
    if let Some((at, k, value)) = pole {
        // Unbounded, the solid has no thinnest extent to resolve.
        return vec![unbounded(span, at, k, value)];
    }
    let warnings: Vec<Diagnostic> = Vec::new();
    let Some(axis) = (0..3)
        .filter(|&k| max[k] > min[k])
        .min_by(|&a, &b| (max[a] - min[a]).total_cmp(&(max[b] - min[b])))
    else {
        return warnings;
    };
    let thinnest = max[axis] - min[axis];
    let radius = (0..3)
        .map(|k| (max[k] - min[k]).powi(2))
        .sum::<f64>()
        .sqrt()
        / 2.0;
    let spacing = (largest + 2.5 * radius) * F32_SPACING;
    if spacing <= RESOLVED_FRACTION * thinnest {
        return warnings;
    }
    vec![Diagnostic::new(
        Code::F32Resolution,
        "the solid is too thin for 32-bit floats where it lies",
    )
    .with_primary(
        span.clone(),
        format!(
            "{} thick along {}, {} from the origin",
            short(thinnest),
            ["x", "y", "z"][axis],
            short(largest)
        ),
    )
    .with_help(format!(
        "shaders compute in f32, which resolves steps of {} there: \
         the picture would show those steps, not the solid",
        short(spacing)
    ))
    .with_help("move the solid towards the origin, or scale it so that its extents are closer")]
}

/// The error for M's partial derivatives (the nodes `derivatives`: the
/// Jacobian's columns, u's first, which the shaders compute exactly, in
/// f32) leaving f32: a constant of theirs past it (d/du u^(2^132) holds
/// 2^132), or a step's value past it on a grid of [`DERIVATIVE_SAMPLES`]
/// per parameter (E0024); else the error for a solid without volume, `M =
/// A` or `M = (u, v, 0)` (E0027): det ∂M/∂(u, v, w) exactly 0 at every
/// sample where it is finite. Nothing of such a solid can be drawn (every
/// face has no area); exactly 0, since a thin solid is still a solid (E0025
/// says when it is too thin for f32).
pub fn check_derivatives(
    graph: &Graph,
    derivatives: &[NodeId],
    ranges: &[Range; 3],
    span: &Span,
) -> Option<Diagnostic> {
    let limit = f32::MAX as f64;
    let past = |x: f64| x.is_finite() && x.abs() > limit;
    if let Some(c) = graph
        .reachable(derivatives)
        .into_iter()
        .filter_map(|id| graph.as_const(id))
        .find(|&c| past(c))
    {
        return Some(
            Diagnostic::new(
                Code::F32Range,
                "the solid's derivatives leave the range of 32-bit floats",
            )
            .with_primary(
                span.clone(),
                format!("a constant in the derivatives of `M` is {}", short(c)),
            )
            .with_help(format!(
                "the shaders compute M's derivatives exactly, in f32, up to {}",
                short(limit)
            ))
            .with_help("use a lower power, or scale the solid's units down"),
        );
    }
    // One pass over the grid for both errors.
    let tape = Tape::new(graph, derivatives);
    let (mut scratch, mut jacobian) = (Vec::new(), [0.0; 9]);
    let (mut finite, mut volume) = (false, false);
    for at in grid(ranges, DERIVATIVE_SAMPLES) {
        tape.eval_into(at, &mut scratch, &mut jacobian);
        if let Some(step) = scratch.iter().copied().find(|&x| past(x)) {
            let what = "a value computed in the derivatives of `M`";
            return Some(out_of_range(span, at, step, what, limit));
        }
        let det = DMat3::from_cols_slice(&jacobian).determinant();
        finite |= det.is_finite();
        volume |= det.is_finite() && det != 0.0;
    }
    (finite && !volume).then(|| {
        Diagnostic::new(Code::NoVolume, "the solid has no volume")
            .with_primary(
                span.clone(),
                "det ∂M/∂(u, v, w) is 0 everywhere: M is a surface, a curve or a point",
            )
            .with_help(
                "a solid needs M to move in three independent directions as u, v and w vary: \
                 `M = (u, v, w)` is a cube, `M = (u, v, 0)` only its bottom",
            )
    })
}

/// Samples per parameter for [`check_derivatives`]: the derivatives' tape
/// is a few times M's, so a coarser grid than the bounds'.
const DERIVATIVE_SAMPLES: usize = 9;

/// The points of an n×n×n grid over the parameter box, ends included.
/// Halvings a range, at most, in the interval search for a pole.
const POLE_LEVELS: u32 = 20;
/// Boxes the search for a pole halves, at most.
const POLE_BOXES: usize = 4096;
/// A box the search cannot narrow further is a pole's when M at its
/// middle or a corner is this many times the size of what the grid
/// samples: a removable 0/0 (sin(w)/w at w = 0) is unbounded in interval
/// arithmetic but keeps its values, and is no pole.
const POLE_GROWTH: f64 = 1e3;

/// Where M grows without bound between the grid's samples, by interval
/// evaluation over the box: a box whose bounds of M are not finite is
/// halved across the axis that leaves a half bounded (across a pole's
/// plane, not along it, where the boxes would double at every level), or
/// where none does the least halved one, within `POLE_BOXES`; a box that
/// no halving narrows (at `POLE_LEVELS` along the axes that did) is the
/// pole's when M at its middle or a corner reaches `POLE_GROWTH` times
/// `size`. That point, the coordinate and its value. A pole along a
/// slanted surface may take more than the budget and go unfound: the
/// grid's samples are then all that speaks for it.
fn interval_pole(tape: &Tape, ranges: &[Range; 3], size: f64) -> Option<([f64; 3], usize, f64)> {
    let (mut intervals, mut values) = (Vec::new(), Vec::new());
    let mut out = [Interval::UNKNOWN; 3];
    let mut unbounded = |b: &[Range; 3]| {
        tape.eval_intervals(
            b.map(|r| Interval::exact(r.lo, r.hi)),
            &mut intervals,
            &mut out,
        );
        out.iter()
            .any(|i| i.is_known() && !(i.lo.is_finite() && i.hi.is_finite()))
    };
    let halves = |b: [Range; 3], axis: usize| {
        let mid = b[axis].lerp(0.5);
        let (mut low, mut high) = (b, b);
        low[axis].hi = mid;
        high[axis].lo = mid;
        [low, high]
    };
    let mut stack = vec![(*ranges, [0u32; 3])];
    let mut halved = 0;
    while let Some((b, levels)) = stack.pop() {
        if !unbounded(&b) {
            continue;
        }
        let open = (0..3).filter(|&k| levels[k] < POLE_LEVELS);
        let across = open
            .clone()
            .find(|&k| halves(b, k).iter().any(|h| !unbounded(h)));
        let axis = match across {
            Some(axis) => Some(axis),
            None if halved < POLE_BOXES => open.min_by_key(|&k| levels[k]),
            None => None,
        };
        let narrowest = across.is_none() && levels.iter().any(|&l| l >= POLE_LEVELS);
        if let (Some(axis), false) = (axis, narrowest) {
            halved += 1;
            let mut next = levels;
            next[axis] += 1;
            stack.extend(halves(b, axis).map(|h| (h, next)));
            continue;
        }
        let corners = (0..8)
            .map(|c| std::array::from_fn(|k| if c >> k & 1 == 1 { b[k].hi } else { b[k].lo }));
        for at in std::iter::once(b.map(|r| r.lerp(0.5))).chain(corners) {
            let mut m = [0.0; 3];
            tape.eval_into(at, &mut values, &mut m);
            if let Some(k) = (0..3).find(|&k| m[k].abs() > POLE_GROWTH * size) {
                return Some((at, k, m[k]));
            }
        }
    }
    None
}

fn grid(ranges: &[Range; 3], n: usize) -> impl Iterator<Item = [f64; 3]> + '_ {
    (0..n * n * n).map(move |i| {
        let idx = [i % n, (i / n) % n, i / (n * n)];
        [0, 1, 2].map(|k| ranges[k].lerp(idx[k] as f64 / (n - 1) as f64))
    })
}

/// The error for a parameter range (written at `span`) too narrow for f32
/// to resolve where it lies: Newton's steps and the edge tolerance
/// (`EDGE_TOLERANCE` of the width) would be lost in rounding.
pub fn check_range(name: &str, range: Range, span: &Span) -> Option<Diagnostic> {
    let spacing = range.lo.abs().max(range.hi.abs()) * F32_SPACING;
    (spacing > EDGE_TOLERANCE * range.width()).then(|| {
        Diagnostic::new(
            Code::F32Resolution,
            format!("the range of `{name}` is too narrow for 32-bit floats where it lies"),
        )
        .with_primary(span.clone(), format!("{} wide", short(range.width())))
        .with_help(format!(
            "shaders compute in f32, which resolves steps of {} there, more than \
             {EDGE_TOLERANCE:e} of the width",
            short(spacing)
        ))
        .with_help(format!(
            "give `{name}` a range near zero, such as [0, {}], and write the solid for it: \
             adding the offset back inside M loses the same precision",
            short(range.width())
        ))
    })
}

/// The warning for M infinite at `at` (coordinate `k`, `value`): a pole
/// or a logarithm of zero in the parameter box, where the solid reaches
/// infinity. It is drawn (what the camera sees of it), but no mesh or
/// integral holds it.
fn unbounded(span: &Span, at: [f64; 3], k: usize, value: f64) -> Diagnostic {
    Diagnostic::new(Code::Unbounded, "the solid is unbounded")
        .with_primary(span.clone(), {
            let (axis, sign) = (["x", "y", "z"][k], if value > 0.0 { "+" } else { "-" });
            let at = format!("u={}, v={}, w={}", short(at[0]), short(at[1]), short(at[2]));
            if value.is_infinite() {
                format!("{axis} of `M` is {sign}∞ at {at}")
            } else {
                format!(
                    "{axis} of `M` grows without bound towards {sign}∞ near {at} (it is {} there)",
                    short(value)
                )
            }
        })
        .with_help(
            "a division by zero, a pole of tan or a logarithm of zero inside the parameter box: \
             `measure` and `export` cannot hold a solid that reaches infinity",
        )
        .with_help("narrow the parameter ranges to keep away from it")
}

fn out_of_range(span: &Span, at: [f64; 3], value: f64, what: &str, limit: f64) -> Diagnostic {
    Diagnostic::new(
        Code::F32Range,
        "the solid's values leave the range of 32-bit floats",
    )
    .with_primary(span.clone(), format!("{what} reaches {}", short(value)))
    .with_help(format!(
        "at u={}, v={}, w={}; the shaders compute in f32 and need magnitudes up to {}",
        short(at[0]),
        short(at[1]),
        short(at[2]),
        short(limit)
    ))
    .with_help("scale the solid's units down, or narrow the parameter ranges")
}

/// A number as a person reads it in a message: six significant digits,
/// with an exponent when it is very large or very small.
fn short(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:.3e}")
    } else {
        let decimals = (5.0 - x.abs().log10().floor()).clamp(0.0, 9.0) as usize;
        let text = format!("{x:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    }
}
