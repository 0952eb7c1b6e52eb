//! The closed forms of the CPU renderer, as the shader's: a convex polygon
//! in one division, a bilinear patch as a quadratic.

use super::tables::FaceBox;
use crate::geom::{DVec2, DVec3, Ray};
use crate::search::Root;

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
            certain: true,
        })
    })
}
