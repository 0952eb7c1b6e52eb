//! A plane face as a convex polygon: the CPU renderer's closed form, and
//! the test the GPU's polygon proxies run (`plan::proxy`).

use crate::geom::{DVec3, Ray};
use crate::tuning::exact_method::EDGE_TOLERANCE;

/// A convex polygon face (`FaceKind::Plane`), as `polygon_hit` in the
/// shader: its plane n · x = d, and each edge moved out to where the
/// parameter across it exceeds its range by the edge tolerance, as the
/// direction into the face and that direction's dot product with a point on
/// the edge (both zero for a collapsed edge, an apex: moved out, it would
/// turn round, so every point is inside it).
#[derive(Clone, Copy)]
pub struct Polygon {
    /// The plane's normal n (not unit).
    pub normal: DVec3,
    /// d.
    pub offset: f64,
    /// Each edge's direction into the face and its offset.
    pub edges: [(DVec3, f64); 4],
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
