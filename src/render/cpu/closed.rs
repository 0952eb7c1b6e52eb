//! The closed forms of the CPU renderer, as the shader's: a convex polygon
//! in one division, a bilinear patch as a quadratic.

use super::tables::FaceBox;
use super::tracer::Root;
use crate::geom::{DVec2, DVec3, Ray};
use crate::shader::exact_method::EDGE_TOLERANCE;

/// A convex polygon face (`FaceKind::Plane`), as `polygon_hit` in the
/// shader: its plane n · x = d, and each edge moved out to where the
/// parameter across it exceeds its range by the edge tolerance, as the
/// direction into the face and that direction's dot product with a point on
/// the edge (both zero for a collapsed edge, an apex: moved out, it would
/// turn round, so every point is inside it).
#[derive(Clone, Copy)]
pub(super) struct Polygon {
    pub normal: DVec3,
    offset: f64,
    edges: [(DVec3, f64); 4],
}

impl Polygon {
    /// From M at the corners of a bilinear face, in winding order.
    pub fn new(corners: [DVec3; 4], radius: f64) -> Polygon {
        let [p00, p10, p11, p01] = corners;
        let at = |s: f64, r: f64| {
            p00 + s * (p10 - p00) + r * (p01 - p00) + s * r * (p11 - p10 - p01 + p00)
        };
        let (lo, hi) = (-EDGE_TOLERANCE, 1.0 + EDGE_TOLERANCE);
        let normal = (p11 - p00).cross(p01 - p10);
        // In winding order: each edge, and its line moved out.
        let edges = [
            (p10 - p00, at(0.0, lo), at(1.0, lo)),
            (p11 - p10, at(hi, 0.0), at(hi, 1.0)),
            (p01 - p11, at(1.0, hi), at(0.0, hi)),
            (p00 - p01, at(lo, 1.0), at(lo, 0.0)),
        ]
        .map(|(edge, p, q)| {
            let inward = match edge.length() <= 1e-6 * radius {
                true => DVec3::ZERO,
                false => normal.cross(q - p),
            };
            (inward, inward.dot(p))
        });
        Polygon {
            normal,
            offset: normal.dot(p00),
            edges,
        }
    }

    /// t where the ray meets the plane, when that point is on the face.
    pub fn hit(&self, ray: &Ray) -> Option<f64> {
        let t = (self.offset - self.normal.dot(ray.origin)) / self.normal.dot(ray.dir);
        let x = ray.at(t);
        let inside = self
            .edges
            .iter()
            .all(|&(inward, offset)| x.dot(inward) >= offset);
        (inside && t.is_finite()).then_some(t)
    }
}

/// The roots on a bilinear patch P + sA + rB + srC, s, r in [0, 1], with
/// M at the box corners `corners` in winding order: projected on two axes
/// across the ray (`across`) it is a quadratic in s. Only the roots on the
/// face are finished (their point, t and normal).
pub(super) fn bilinear_roots(
    corners: [DVec3; 4],
    fbox: FaceBox,
    ray: &Ray,
    across: [DVec3; 2],
) -> [Option<Root>; 2] {
    let [p00, p10, p11, p01] = corners;
    let a = p10 - p00;
    let b = p01 - p00;
    let c = p11 - p10 - p01 + p00;
    let [e1, e2] = across;
    let o = p00 - ray.origin;
    let k = [e1.dot(o), e1.dot(a), e1.dot(b), e1.dot(c)];
    let l = [e2.dot(o), e2.dot(a), e2.dot(b), e2.dot(c)];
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
    s.map(|si| {
        let si = si?;
        let (dk, dl) = (k[2] + k[3] * si, l[2] + l[3] * si);
        let r = if dk.abs() >= dl.abs() {
            -(k[0] + k[1] * si) / dk
        } else {
            -(l[0] + l[1] * si) / dl
        };
        let ab = fbox.lerp(DVec2::new(si, r));
        if !fbox.holds(ab) {
            return None;
        }
        let point = p00 + a * si + b * r + c * (si * r);
        // ∂M/∂a × ∂M/∂b, as a Newton root's: s and r are fractions of the
        // box, so their cross product is that times the box's area.
        let area = (fbox.hi - fbox.lo).element_product();
        Some(Root {
            ab,
            t: (point - ray.origin).dot(ray.dir),
            normal: (a + c * r).cross(b + c * si) / area,
        })
    })
}

/// Two unit directions across the ray, for projecting bilinear patches.
pub(super) fn across(dir: DVec3) -> [DVec3; 2] {
    let helper = if dir.x.abs() > 0.7 {
        DVec3::Y
    } else {
        DVec3::X
    };
    let e1 = dir.cross(helper).normalize();
    [e1, dir.cross(e1)]
}
