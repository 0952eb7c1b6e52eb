//! The box that holds the points of a region of a face (a Newton cell, a
//! quarter, a proxy's part): the CPU renderer culls its cells by it, and
//! the GPU's proxies are drawn as it.

use super::Surface;
use super::SurfacePoint;
use crate::geom::{DVec2, DVec3, Ray};

/// Each side of a cell's box moves out by this fraction of its largest
/// extent besides its bulges, for rounding.
const BOX_ROUNDING: f64 = 1e-3;

/// A Newton cell's points in a frame at its centre: along ∂M/∂a, along the
/// normal, and across both, with the range each coordinate takes (sampled,
/// and widened by the margin). A ray that misses it misses the cell.
#[derive(Clone, Copy)]
pub struct CellBox {
    centre: DVec3,
    axes: [DVec3; 3],
    lo: DVec3,
    hi: DVec3,
}

impl CellBox {
    /// The box of a cell's `points`, an n × n grid over it (row by row
    /// along a), in the frame at its `centre`.
    pub fn around(centre: &SurfacePoint, points: &[DVec3], n: usize) -> Option<CellBox> {
        let along = centre.d_a.normalize();
        let normal = centre.d_a.cross(centre.d_b).normalize();
        let axes = [along, normal, normal.cross(along)];
        if !axes.iter().all(|a| a.is_finite()) {
            return None;
        }
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for &p in points {
            let gap = p - centre.point;
            let x = DVec3::new(axes[0].dot(gap), axes[1].dot(gap), axes[2].dot(gap));
            lo = lo.min(x);
            hi = hi.max(x);
        }
        let extent = (hi - lo).max_element();
        if !extent.is_finite() {
            return None;
        }
        // Between the samples the cell departs from the bilinear
        // interpolation of the nearest four (which the box holds, being
        // convex) by about an eighth of the second differences along a and
        // b: the box moves out by eight times that, and by a sliver of its
        // extent for rounding.
        let mut bend = [0.0f64; 2];
        for j in 0..n {
            for i in 1..n - 1 {
                let at = |k: usize, along_a: bool| match along_a {
                    true => points[j * n + k],
                    false => points[k * n + j],
                };
                for (axis, along_a) in [true, false].into_iter().enumerate() {
                    let [p, q, r] = [i - 1, i, i + 1].map(|k| at(k, along_a));
                    bend[axis] = bend[axis].max((p - 2.0 * q + r).length());
                }
            }
        }
        let pad = bend[0] + bend[1] + BOX_ROUNDING * extent;
        Some(CellBox {
            centre: centre.point,
            axes,
            lo: lo - pad,
            hi: hi + pad,
        })
    }

    /// Where the ray enters the box, if it meets it and enters before
    /// `limit`.
    pub fn entry_before(&self, ray: &Ray, limit: f64) -> Option<f64> {
        let gap = ray.origin - self.centre;
        let (mut enter, mut leave) = (f64::NEG_INFINITY, f64::INFINITY);
        for k in 0..3 {
            let (o, d) = (self.axes[k].dot(gap), self.axes[k].dot(ray.dir));
            let inv = 1.0 / d;
            let (t0, t1) = ((self.lo[k] - o) * inv, (self.hi[k] - o) * inv);
            enter = enter.max(t0.min(t1));
            leave = leave.min(t0.max(t1));
        }
        (enter <= leave && enter < limit).then_some(enter)
    }

    /// The box's frame (centre and axes) and its range along each axis.
    pub fn frame(&self) -> (DVec3, [DVec3; 3], DVec3, DVec3) {
        (self.centre, self.axes, self.lo, self.hi)
    }

    /// Whether the point is in the box.
    pub fn holds(&self, x: DVec3) -> bool {
        let gap = x - self.centre;
        (0..3).all(|k| {
            let c = self.axes[k].dot(gap);
            c >= self.lo[k] && c <= self.hi[k]
        })
    }
}

impl Surface {
    /// The box of the region of parameters [lo, lo + size], from `n` × `n`
    /// samples of it (row by row along a) in the frame at its centre; None
    /// where that frame degenerates (a pole).
    pub fn region_box(
        &self,
        lo: DVec2,
        size: DVec2,
        n: usize,
        scratch: &mut Vec<f64>,
    ) -> Option<CellBox> {
        let points: Vec<DVec3> = (0..n * n)
            .map(|s| {
                let x = DVec2::new((s % n) as f64, (s / n) as f64) / (n - 1) as f64;
                let ab = lo + x * size;
                self.point(ab.x, ab.y, scratch)
            })
            .collect();
        let centre = lo + 0.5 * size;
        CellBox::around(&self.eval(centre.x, centre.y, scratch), &points, n)
    }
}
