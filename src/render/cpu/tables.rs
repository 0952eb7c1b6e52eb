//! What the CPU renderer finds once per surface, from the boundary plan: a
//! polygon face's edges, and each face's parameter box.

use crate::geom::DVec2;
use crate::plan::{FaceKind, Polygon, Surface};
use crate::tuning::exact_method::EDGE_TOLERANCE;

/// A surface with its tables.
pub(super) struct SurfaceTable {
    pub surface: Surface,
    /// A plane face's polygon.
    pub polygon: Option<Polygon>,
}

impl SurfaceTable {
    /// The tables of `surface`.
    pub fn new(surface: Surface, radius: f64) -> SurfaceTable {
        SurfaceTable {
            polygon: (surface.kind == FaceKind::Plane)
                .then(|| Polygon::new(surface.corners, radius)),
            surface,
        }
    }

    /// The surface's parameter box.
    pub fn face_box(&self) -> FaceBox {
        let [ra, rb] = self.surface.map.ranges;
        FaceBox {
            lo: DVec2::new(ra.lo, rb.lo),
            hi: DVec2::new(ra.hi, rb.hi),
        }
    }
}

/// A face's parameter box, as `FaceBox` in the shader.
#[derive(Clone, Copy)]
pub(super) struct FaceBox {
    pub lo: DVec2,
    pub hi: DVec2,
}

impl FaceBox {
    /// Whether `ab` is on the face, within the edge tolerance.
    pub fn holds(&self, ab: DVec2) -> bool {
        let slack = EDGE_TOLERANCE * (self.hi - self.lo);
        ab.cmpge(self.lo - slack).all() && ab.cmple(self.hi + slack).all()
    }

    /// The parameters at fractions `sr` of the box.
    pub fn lerp(&self, sr: DVec2) -> DVec2 {
        self.lo + sr * (self.hi - self.lo)
    }
}
