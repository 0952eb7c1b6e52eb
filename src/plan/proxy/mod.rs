//! The plan's surfaces as geometry a rasteriser draws around them, the
//! GPU's proxies (`shaders/proxy.wgsl`): each fragment of a proxy solves
//! only its own surface, near where the proxy lies. A curved or flat face
//! is a shell ([`Shell`]): its parameter grid pushed out and in along the
//! normals by more than the face strays from the grid's triangles, closed
//! at the face's borders, so that a ray meets the face only inside it. A
//! bilinear face is held by boxes, a cell of the fold by a cube about its
//! sphere ([`Proxy`]). A plane face is its own outline (moved out past the
//! face), whose depth is its root's.

use crate::geom::{DVec2, DVec3};
use crate::look::FOLD_FACE;
use crate::plan::{BoundaryPlan, CellBox, FaceKind, Polygon};
use crate::tuning::exact_method::EDGE_TOLERANCE;

mod shell;
#[cfg(test)]
mod tests;

pub use shell::{shells, Facing, Prism, Shell, ShellCorner};

/// Bits of a cell's row and of its column in a part's id; the surface is
/// above them (the shader's `PROXY_AXIS_BITS`).
pub const AXIS_BITS: u32 = 12;
/// The values the shader's proxy ids, shells and marks are read with.
pub const IDS: [(&str, u32); 3] = [
    ("PROXY_AXIS_BITS", AXIS_BITS),
    ("SHELL_STEPS", SHELL_STEPS),
    ("MARK_TILE", MARK_TILE),
];
/// Newton steps from a shell fragment's start, at most: from the
/// parameters interpolated over a shell's triangle a root converges in two
/// or three.
pub const SHELL_STEPS: u32 = 8;
/// The side, in pixels, of the tiles in which the renderer keeps where
/// shell fragments proved nothing (the shader's `MARK_TILE`): the last
/// passes draw only the tiles with such a pixel.
pub const MARK_TILE: u32 = 16;
/// A shell's grid squares per Newton cell along each parameter: a cell
/// turns by up to 45°, a square by about 6°.
const SHELL_SPLIT: u32 = 8;
/// A shell's grid squares along each parameter at least, on a face that
/// does not fold (`outward`): the squares within `WALL_RING` of its border
/// are drawn whole, sides and both sheets, so a face of one or two cells
/// would be mostly border (the pillow's faces were; the cone drew 2.2
/// fragments a covered pixel with 8 squares along its height, 1.75 with
/// 16). A folded face's prisms are all drawn whole: more squares, more
/// sides.
const MIN_SQUARES: u32 = 16;
/// Samples per side of a grid square where the face's distance from the
/// square's two triangles is measured.
const SHELL_SAMPLES: usize = 5;
/// A shell's half-thickness, in the largest distance sampled (between the
/// samples the face may stray further), besides `PAD`.
const SHELL_SAFETY: f64 = 2.0;
/// The proxies' near plane, in bounding radii from the eye: an eye this
/// close to a box counts as inside it.
pub const NEAR: f64 = 1e-3;
/// Every box moves out by this fraction of the bounding radius besides its
/// own margins: a root counts up to the edge tolerance past a face's edge,
/// outside the points the box was made to hold.
const PAD: f64 = 1e-3;
/// Boxes per side of a bilinear face, each its sub-patch's: every fragment
/// of a box runs the face's closed form, so few boxes cost the fewest
/// fragments a pixel (the hexahedron at 1024×1024 on lavapipe: 122 ms with
/// 2 a side, 137 with 4, 157 with 8).
const BILINEAR_SPLIT: u32 = 2;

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

/// The boxes of `plan`'s bilinear faces and of its fold's cells, for a
/// solid of bounding radius `radius`.
pub fn proxies(plan: &BoundaryPlan, radius: f64) -> Vec<Proxy> {
    let pad = PAD * radius;
    let mut scratch = Vec::new();
    let mut out = Vec::new();
    for (k, surface) in plan.surfaces.iter().enumerate() {
        if surface.kind != FaceKind::Bilinear {
            continue;
        }
        let [ra, rb] = surface.map.ranges;
        let lo = DVec2::new(ra.lo, rb.lo);
        let part = DVec2::new(ra.hi - ra.lo, rb.hi - rb.lo) / BILINEAR_SPLIT as f64;
        for s in 0..BILINEAR_SPLIT * BILINEAR_SPLIT {
            let corner =
                lo + DVec2::new((s % BILINEAR_SPLIT) as f64, (s / BILINEAR_SPLIT) as f64) * part;
            let id = id(k as u32, 0, 0);
            // Where a region's frame degenerates (a collapsed edge), the
            // cube of the face's sphere about the region's centre.
            out.push(match surface.region_box(corner, part, 2, &mut scratch) {
                Some(cell_box) => Proxy::new(&cell_box, id, pad),
                None => {
                    let centre = corner + 0.5 * part;
                    let centre = surface.point(centre.x, centre.y, &mut scratch);
                    Proxy::cube(centre, surface.sphere.radius + pad, id)
                }
            });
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
