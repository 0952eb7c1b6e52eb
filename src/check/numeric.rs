//! Whether the shaders' 32-bit floats can hold and resolve a solid. The
//! renderers' shaders compute in f32; a solid whose values leave its range
//! would come out as infinities (or fail to compile), and one too small for
//! where it lies would come out as a coarse, wrong picture. Both are the
//! user's to fix, so each is a located error, found by sampling M on the
//! grid that the bounds are sampled on.

use crate::diagnostic::{Code, Diagnostic, Span};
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
/// a sample.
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
    let warnings: Vec<Diagnostic> = pole
        .map(|(at, k, value)| unbounded(span, at, k, value))
        .into_iter()
        .collect();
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
        .with_primary(
            span.clone(),
            format!(
                "{} of `M` is {}∞ at u={}, v={}, w={}",
                ["x", "y", "z"][k],
                if value > 0.0 { "+" } else { "-" },
                short(at[0]),
                short(at[1]),
                short(at[2])
            ),
        )
        .with_help(
            "a division by zero or a logarithm of zero inside the parameter box: \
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
