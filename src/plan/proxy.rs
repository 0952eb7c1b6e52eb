//! The plan's parts held by boxes, the proxies a rasteriser draws so that
//! each pixel searches only the part its ray meets first (the GPU's proxy
//! pipeline, `shaders/proxy.wgsl`). A part is what a search visits as one
//! unit: a quarter of a Newton cell of a curved face, a whole plane,
//! bilinear or flat face, a cell of the fold. Every point of a part (out to
//! the edge tolerance past its face's edges) lies inside its boxes; a plane
//! face is its own proxy, its outline (moved out past the face), whose depth
//! is its root's.

use super::{BoundaryPlan, CellBox, FaceKind, Polygon};
use crate::geom::{DVec2, DVec3};
use crate::shader::exact_method::EDGE_TOLERANCE;
use crate::shader::look::FOLD_FACE;

/// Bits of a cell's row and of its column in a part's id; the surface is
/// above them (the shader's `PROXY_AXIS_BITS`).
pub const AXIS_BITS: u32 = 12;
/// The id where no box is.
pub const NONE: u32 = u32::MAX;
/// The values the shader's proxy ids are read with.
pub const IDS: [(&str, u32); 2] = [("PROXY_AXIS_BITS", AXIS_BITS), ("PROXY_NONE", NONE)];
/// The proxies' near plane, in bounding radii from the eye: an eye this
/// close to a box counts as inside it.
pub const NEAR: f64 = 1e-3;
/// Every box moves out by this fraction of the bounding radius besides its
/// own margins: a root counts up to the edge tolerance past a face's edge,
/// outside the points the box was made to hold.
const PAD: f64 = 1e-3;
/// Samples per side of a quarter's box.
const QUARTER_SAMPLES: usize = 9;
/// Boxes per side of a bilinear face: its sub-patches, each in the box of
/// its corners, hold it tighter than one box of the whole.
const BILINEAR_SPLIT: u32 = 8;

/// A box that holds (part of) a part, and the part's id.
#[derive(Clone, Copy, Debug)]
pub struct Proxy {
    /// The centre of the box's frame.
    pub centre: DVec3,
    /// Its axes, a right-handed orthonormal frame.
    pub axes: [DVec3; 3],
    /// The least coordinate along each axis.
    pub lo: DVec3,
    /// The greatest coordinate along each axis.
    pub hi: DVec3,
    /// The part: its surface (the fold's face for a fold cell) shifted by
    /// twice `AXIS_BITS`, the cell's row by `AXIS_BITS`, its column.
    pub id: u32,
}

impl Proxy {
    fn new(cell_box: &CellBox, id: u32, pad: f64) -> Proxy {
        let (centre, mut axes, mut lo, mut hi) = cell_box.frame();
        if axes[0].cross(axes[1]).dot(axes[2]) < 0.0 {
            axes[2] = -axes[2];
            (lo.z, hi.z) = (-hi.z, -lo.z);
        }
        Proxy {
            centre,
            axes,
            lo: lo - DVec3::splat(pad),
            hi: hi + DVec3::splat(pad),
            id,
        }
    }

    /// A cube of half-side `r` about `centre` (where a frame degenerates).
    fn cube(centre: DVec3, r: f64, id: u32) -> Proxy {
        Proxy {
            centre,
            axes: [DVec3::X, DVec3::Y, DVec3::Z],
            lo: DVec3::splat(-r),
            hi: DVec3::splat(r),
            id,
        }
    }

    /// Whether `x` is within `margin` of the box.
    pub fn holds(&self, x: DVec3, margin: f64) -> bool {
        let gap = x - self.centre;
        (0..3).all(|k| {
            let c = self.axes[k].dot(gap);
            c >= self.lo[k] - margin && c <= self.hi[k] + margin
        })
    }
}

/// A plane face as its own proxy: its outline, the convex quadrilateral (a
/// triangle where an edge collapses) of its corners moved out by
/// `OUTLINE_MARGIN`, in winding order, which a rasteriser covers wherever
/// the face is; the face's polygon, whose test the fragment runs; and its
/// id.
#[derive(Clone, Copy)]
pub struct Outline {
    /// The outline's corners, in winding order.
    pub corners: [DVec3; 4],
    /// The face.
    pub polygon: Polygon,
    /// The face's part.
    pub id: u32,
}

impl Outline {
    /// Whether `x` is within `margin` of the outline's plane, inside its
    /// slab's edges moved out by `margin` too.
    pub fn near(&self, x: DVec3, margin: f64) -> bool {
        let n = self.polygon.normal;
        let length = n.length();
        let off_plane = (n.dot(x) - self.polygon.offset).abs() <= margin * length;
        off_plane
            && self
                .polygon
                .edges
                .iter()
                .all(|&(inward, offset)| x.dot(inward) >= offset - margin * inward.length())
    }
}

/// How far past a plane face's range (a fraction of each parameter's
/// width) its outline reaches: ten times the edge tolerance its test keeps,
/// so that rasterising rounds no pixel of the face away.
const OUTLINE_MARGIN: f64 = 10.0 * EDGE_TOLERANCE;

/// The plane faces of `plan`'s boundary as outlines, for a solid of
/// bounding radius `radius`.
pub fn outlines(plan: &BoundaryPlan, radius: f64) -> Vec<Outline> {
    let (lo, hi) = (-OUTLINE_MARGIN, 1.0 + OUTLINE_MARGIN);
    (0..)
        .zip(&plan.surfaces)
        .filter(|(_, s)| s.kind == FaceKind::Plane)
        .map(|(k, surface)| {
            let [p00, p10, p11, p01] = surface.corners;
            let at = |s: f64, r: f64| {
                p00 + s * (p10 - p00) + r * (p01 - p00) + s * r * (p11 - p10 - p01 + p00)
            };
            Outline {
                corners: [at(lo, lo), at(hi, lo), at(hi, hi), at(lo, hi)],
                polygon: Polygon::new(surface.corners, radius),
                id: id(k, 0, 0),
            }
        })
        .collect()
}

/// The id of cell (column, row) of surface `surface`.
pub fn id(surface: u32, column: u32, row: u32) -> u32 {
    surface << (2 * AXIS_BITS) | row << AXIS_BITS | column
}

/// The boxes of `plan`'s boundary (all but its plane faces), for a solid
/// of bounding radius `radius`.
pub fn proxies(plan: &BoundaryPlan, radius: f64) -> Vec<Proxy> {
    let pad = PAD * radius;
    let mut scratch = Vec::new();
    let mut out = Vec::new();
    for (k, surface) in plan.surfaces.iter().enumerate() {
        let k = k as u32;
        let [ra, rb] = surface.map.ranges;
        let lo = DVec2::new(ra.lo, rb.lo);
        let size = DVec2::new(ra.hi - ra.lo, rb.hi - rb.lo);
        // Boxes of an n × n grid of regions, with the id of each region
        // and its samples a side; where a region's frame degenerates (a
        // pole), the cube of its reach (the quarter grid's, or the face's
        // sphere) about its centre.
        let quarters = surface.cells.map(|c| 2 * c);
        let mut grid = |n: [u32; 2], samples: usize, id_of: &dyn Fn(u32, u32) -> u32| {
            let part = size / DVec2::new(n[0] as f64, n[1] as f64);
            for row in 0..n[1] {
                for column in 0..n[0] {
                    let corner = lo + DVec2::new(column as f64, row as f64) * part;
                    let id = id_of(column, row);
                    match surface.region_box(corner, part, samples, &mut scratch) {
                        Some(cell_box) => out.push(Proxy::new(&cell_box, id, pad)),
                        None => {
                            let quarter = (row * n[0] + column) as usize;
                            let reach = (n == quarters)
                                .then(|| surface.reach.quarters.get(quarter).copied())
                                .flatten();
                            let centre = corner + 0.5 * part;
                            let centre = surface.point(centre.x, centre.y, &mut scratch);
                            let r = reach.unwrap_or(surface.sphere.radius) + pad;
                            out.push(Proxy::cube(centre, r, id));
                        }
                    }
                }
            }
        };
        match surface.kind {
            FaceKind::Bilinear => grid([BILINEAR_SPLIT; 2], 2, &|_, _| id(k, 0, 0)),
            FaceKind::Curved => grid(quarters, QUARTER_SAMPLES, &|column, row| id(k, column, row)),
            // A flat face is searched whole: one division finds its point,
            // and its cells' boxes (a disc's wedges, all about its centre)
            // overlap too much to tell a cell.
            FaceKind::Flat => grid(quarters, QUARTER_SAMPLES, &|_, _| id(k, 0, 0)),
            FaceKind::Plane | FaceKind::Seam | FaceKind::Degenerate => {}
        }
    }
    for (c, cell) in plan.fold.iter().flat_map(|f| &f.cells).enumerate() {
        let c = c as u32;
        let id = id(FOLD_FACE as u32, c & ((1 << AXIS_BITS) - 1), c >> AXIS_BITS);
        out.push(Proxy::cube(
            cell.sphere.center,
            cell.sphere.radius + pad,
            id,
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::exact_method::EDGE_TOLERANCE;

    /// Every part's points, sampled four times as densely as its boxes
    /// were made from and out to the edge tolerance past the face's edges,
    /// lie in one of the part's boxes, on every example; a fold cell's
    /// sphere in its cube.
    #[test]
    fn boxes_hold_their_parts() {
        let mut checked = 0;
        for (path, solid) in crate::example_solids() {
            let radius = solid.bounds().radius;
            let plan = solid.plan();
            let boxes = proxies(plan, radius);
            let mut scratch = Vec::new();
            let outlines = outlines(plan, radius);
            for (k, surface) in plan.surfaces.iter().enumerate() {
                if !surface.kind.is_boundary() {
                    continue;
                }
                // A plane face's outline is in its plane, around it.
                if let Some(outline) = outlines.iter().find(|o| o.id == id(k as u32, 0, 0)) {
                    let n = outline.polygon.normal.normalize();
                    for (corner, outer) in surface.corners.iter().zip(outline.corners) {
                        let off = n.dot(outer - *corner);
                        assert!(off.abs() <= 1e-9 * radius, "{}: {off}", path.display());
                        let inside = outline
                            .polygon
                            .edges
                            .iter()
                            .all(|&(i, d)| outer.dot(i) >= d);
                        let collapsed =
                            outline.polygon.edges.iter().any(|&(i, _)| i == DVec3::ZERO);
                        assert!(
                            !inside || collapsed,
                            "{}: an outline corner inside",
                            path.display()
                        );
                    }
                    continue;
                }
                let [ra, rb] = surface.map.ranges;
                let whole = surface.kind != FaceKind::Curved;
                let grid = match whole {
                    true => [1, 1],
                    false => surface.cells.map(|c| 2 * c),
                };
                let sides = surface.cells.map(|c| 2 * c);
                let n = 4 * (QUARTER_SAMPLES - 1) * sides[0].max(sides[1]) as usize + 1;
                let slack = [ra.hi - ra.lo, rb.hi - rb.lo].map(|w| EDGE_TOLERANCE * w);
                for s in 0..n * n {
                    let x = [(s % n) as f64, (s / n) as f64].map(|c| c / (n - 1) as f64);
                    // Out past the edges by the tolerance.
                    let a = ra.lo - slack[0] + x[0] * (ra.hi - ra.lo + 2.0 * slack[0]);
                    let b = rb.lo - slack[1] + x[1] * (rb.hi - rb.lo + 2.0 * slack[1]);
                    let point = surface.point(a, b, &mut scratch);
                    if !point.is_finite() {
                        continue;
                    }
                    let part = match whole {
                        true => id(k as u32, 0, 0),
                        false => {
                            let fraction =
                                [(a - ra.lo) / (ra.hi - ra.lo), (b - rb.lo) / (rb.hi - rb.lo)];
                            let [column, row] = [0, 1].map(|i| {
                                ((fraction[i].max(0.0) * grid[i] as f64) as u32).min(grid[i] - 1)
                            });
                            id(k as u32, column, row)
                        }
                    };
                    let held = boxes.iter().any(|p| p.id == part && p.holds(point, 0.0));
                    assert!(
                        held,
                        "{}: surface {k}, M({a}, {b}) outside its part's boxes",
                        path.display()
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 100_000, "only {checked} points checked");
    }
}
