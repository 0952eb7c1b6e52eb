//! The plan's surfaces as geometry a rasteriser draws around them, the
//! GPU's proxies (`shaders/proxy.wgsl`): each fragment of a proxy solves
//! only its own surface, near where the proxy lies. A curved or flat face
//! is a shell ([`Shell`]): its parameter grid pushed out and in along the
//! normals by more than the face strays from the grid's triangles, closed
//! at the face's borders, so that a ray meets the face only inside it. A
//! bilinear face is held by boxes, a cell of the fold by a cube about its
//! sphere ([`Proxy`]). A plane face is its own outline (moved out past the
//! face), whose depth is its root's.

use super::{BoundaryPlan, CellBox, FaceKind, Polygon};
use crate::geom::Sphere;
use crate::geom::{DVec2, DVec3};
use crate::look::FOLD_FACE;
use crate::solid::Solid;
use crate::tuning::exact_method::EDGE_TOLERANCE;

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

/// One corner of a shell's triangle: where it is, the face's parameters
/// there, the surface, and how far from a fragment's point on the
/// triangle a root may lie to be the fragment's (the same at its three
/// corners).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellCorner {
    /// The corner.
    pub position: DVec3,
    /// The face's free parameters a, b at the grid point it was pushed
    /// from.
    pub params: DVec2,
    /// The surface's index in the plan.
    pub surface: u32,
    /// Twice the longest side of the grid square, and the shell's
    /// thickness.
    pub reach: f64,
    /// The prism's `Prism::facing`: its normals' cone.
    pub facing: Facing,
    /// The prism's `Prism::bulges`.
    pub bulges: bool,
    /// Around the prism.
    pub sphere: Sphere,
}

/// The outward normals of a prism's part of the face: within `spread`
/// (radians) of `axis`. A ray from outside the solid enters it at its
/// nearest root, where the outward normal faces the ray: where every
/// normal of a prism faces away from the eye, the prism holds no nearest
/// root and is not drawn. A folded solid's faces do not bound it: their
/// prisms are always drawn (a spread of π).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facing {
    /// The unit axis (zero where the spread is π).
    pub axis: DVec3,
    /// The largest angle from the axis, in radians.
    pub spread: f64,
}

impl Facing {
    /// Always drawn.
    const ANY: Facing = Facing {
        axis: DVec3::ZERO,
        spread: std::f64::consts::PI,
    };
}

/// A grid square's prism: its corners M pushed out along the face's
/// normal and in (by the shell's thickness), and out along the face away
/// from the square (each side by the thickness or more), with the
/// parameters at each corner.
#[derive(Clone, Copy, Debug)]
pub struct Prism {
    /// The corners (0, 0), (1, 0), (1, 1), (0, 1) of the square, pushed
    /// out along the normal, then in.
    pub sheets: [[DVec3; 4]; 2],
    /// The face's parameters at those corners.
    pub params: [DVec2; 4],
    /// `ShellCorner::reach`.
    pub reach: f64,
    /// Its part of the face's outward normals.
    pub facing: Facing,
    /// Whether its part of the face bulges out (convex seen from outside,
    /// sampled): there a ray that Newton brings no nearer than where the
    /// face turns edge-on to it passes the face, a miss the fragment may
    /// prove. On a saddle or a hollow such a ray may still cross the face.
    pub bulges: bool,
    /// Where only its sheet on the face's outward side is drawn (`shell`
    /// says why the rest need not be), that sheet's index in `sheets`;
    /// None where all of it is drawn.
    pub outer: Option<usize>,
}

impl Prism {
    /// How many of `TRIANGLES` make one sheet.
    const SHEET_TRIANGLES: usize = 2;

    /// Its closed surface as twelve triangles (each quadrilateral split
    /// along one diagonal; the outer sheet's `SHEET_TRIANGLES`, the inner
    /// one's, then the sides'), each corner a corner of the square and its
    /// sheet (0 outer, 1 inner), all anticlockwise seen from outside
    /// where the outer sheet lies along the normal of the square's turn
    /// from (0, 0) to (1, 0) to (1, 1).
    const TRIANGLES: [[(usize, usize); 3]; 12] = {
        let (o, i) = (0, 1);
        [
            [(0, o), (1, o), (2, o)],
            [(0, o), (2, o), (3, o)],
            [(0, i), (2, i), (1, i)],
            [(0, i), (3, i), (2, i)],
            [(0, i), (1, i), (1, o)],
            [(0, i), (1, o), (0, o)],
            [(1, i), (2, i), (2, o)],
            [(1, i), (2, o), (1, o)],
            [(2, i), (3, i), (3, o)],
            [(2, i), (3, o), (2, o)],
            [(3, i), (0, i), (0, o)],
            [(3, i), (0, o), (3, o)],
        ]
    };

    /// Its closed surface as triangles.
    pub fn faces(&self) -> [[DVec3; 3]; 12] {
        Prism::TRIANGLES.map(|t| t.map(|(k, sheet)| self.sheets[sheet][k]))
    }

    /// The volume its surface encloses, negative where its triangles
    /// face in.
    fn volume(&self) -> f64 {
        self.faces()
            .iter()
            .map(|[a, b, c]| a.dot(b.cross(*c)))
            .sum::<f64>()
            / 6.0
    }

    /// Whether `x` is within `margin` of its box.
    fn near(&self, x: DVec3, margin: f64) -> bool {
        let corners = self.sheets.iter().flatten();
        let lo = corners.clone().fold(DVec3::INFINITY, |lo, &c| lo.min(c));
        let hi = corners.fold(DVec3::NEG_INFINITY, |hi, &c| hi.max(c));
        x.cmpge(lo - margin).all() && x.cmple(hi + margin).all()
    }

    /// The sphere about its corners' centroid through the farthest.
    pub fn sphere(&self) -> Sphere {
        let corners = self.sheets.iter().flatten();
        let center = corners.clone().sum::<DVec3>() / 8.0;
        let radius = corners.map(|c| (*c - center).length()).fold(0.0, f64::max);
        Sphere { center, radius }
    }
}

/// A curved or flat face's shell: a grid over its parameters (out to the
/// edge tolerance past its range) whose squares' prisms each hold the
/// square's part of the face, the face straying from the square's two
/// triangles by less than half the thickness (sampled). A ray meets the
/// face only inside a prism, after crossing its surface, which the
/// rasteriser draws.
#[derive(Clone, Debug)]
pub struct Shell {
    /// The surface's index in the plan.
    pub surface: u32,
    /// Grid squares along a and b.
    pub squares: [usize; 2],
    /// The squares' prisms, row by row along a.
    pub prisms: Vec<Prism>,
}

impl Shell {
    /// The triangles a rasteriser draws: every prism's surface, or its
    /// outer sheet alone where only that is drawn (`Prism::outer`).
    pub fn corners(&self) -> impl Iterator<Item = [ShellCorner; 3]> + '_ {
        self.prisms.iter().flat_map(move |prism| {
            let sphere = prism.sphere();
            let drawn = match prism.outer {
                Some(sheet) => sheet * Prism::SHEET_TRIANGLES..(sheet + 1) * Prism::SHEET_TRIANGLES,
                None => 0..Prism::TRIANGLES.len(),
            };
            Prism::TRIANGLES[drawn].iter().map(move |t| {
                t.map(|(k, sheet)| ShellCorner {
                    position: prism.sheets[sheet][k],
                    params: prism.params[k],
                    surface: self.surface,
                    reach: prism.reach,
                    facing: prism.facing,
                    bulges: prism.bulges,
                    sphere,
                })
            })
        })
    }

    /// Whether `x` is within `margin` of the box around some prism.
    pub fn near(&self, x: DVec3, margin: f64) -> bool {
        self.prisms.iter().any(|p| p.near(x, margin))
    }
}

/// The shells of `solid`'s curved and flat faces; None where a face's
/// point at its grid is not finite (undefined there: no shell can be
/// made).
pub fn shells(solid: &Solid) -> Option<Vec<Shell>> {
    let plan = solid.plan();
    (0..)
        .zip(&plan.surfaces)
        .filter(|(_, s)| matches!(s.kind, FaceKind::Curved | FaceKind::Flat))
        .map(|(k, surface)| shell(k, surface, solid))
        .collect()
}

/// Which way the outward normal of `surface` turns from its ∂M/∂a ×
/// ∂M/∂b: 1 or -1, where det J keeps one sign over the solid's samples
/// (0 where it changes: a folded solid's faces do not bound it). The
/// solid lies on the side of the face its fixed parameter moves into.
fn outward(surface: &super::Surface, solid: &Solid) -> f64 {
    let (lo, hi) = match solid.folds().sampled {
        Some(range) => range,
        None => return 0.0,
    };
    if lo <= 0.0 && hi >= 0.0 {
        return 0.0;
    }
    let mut scratch = Vec::new();
    let [ra, rb] = surface.map.ranges;
    let (a, b) = (ra.lerp(0.5), rb.lerp(0.5));
    let e = surface.eval(a, b, &mut scratch);
    let fixed = surface.map.fixed;
    let range = solid.range(fixed);
    let mut inside = surface.map.params(a, b);
    let into = match surface.map.value <= range.lerp(0.5) {
        true => 1.0,
        false => -1.0,
    };
    inside[fixed as usize] += into * 1e-3 * range.width();
    let tape = solid.point_tape();
    let point = |p: [f64; 3]| DVec3::from_slice(&tape.eval(p));
    let inward = point(inside) - point(surface.map.params(a, b));
    -inward.dot(e.d_a.cross(e.d_b)).signum()
}

/// How far past the largest angle between the samples' normals and their
/// mean a square's normals may turn between the samples, in radians (a
/// square turns by about 6°, its samples a quarter of that apart).
const FACING_MARGIN: f64 = 0.1;

/// The squares within this many of a face's border keep their sides
/// (`Prism::outer`): a fragment takes a root within its prism's reach,
/// two squares.
const WALL_RING: usize = 2;

/// The cone of `normals`, the outward normals sampled over a square (any
/// where a sample has none: an apex, a pole; or the solid folds).
fn facing(normals: &[DVec3]) -> Facing {
    let axis = normals.iter().sum::<DVec3>().normalize_or_zero();
    if axis == DVec3::ZERO || normals.contains(&DVec3::ZERO) {
        return Facing::ANY;
    }
    let spread = normals
        .iter()
        .map(|n| n.dot(axis).clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max);
    Facing {
        axis,
        spread: spread + FACING_MARGIN,
    }
}

/// Whether a square's face bulges out, from its `SHELL_SAMPLES` ×
/// `SHELL_SAMPLES` sampled points and unit outward normals (row by row):
/// between every two neighbours (along either parameter and both
/// diagonals) the normal turns the way the point moves, as on a sphere,
/// or not at all, as along a cylinder's side: (n₂ − n₁)·(p₂ − p₁) ≥ 0, to
/// a turn of 10⁻⁹ radians. Not where a normal is missing (an apex, a pole,
/// a fold).
fn bulges(points: &[DVec3], normals: &[DVec3]) -> bool {
    let n = SHELL_SAMPLES as isize;
    let at = |x: isize, y: isize| (y * n + x) as usize;
    let inside = |x: isize, y: isize| (0..n).contains(&x) && (0..n).contains(&y);
    let mut pairs = (0..n * n).flat_map(|k| {
        let (x, y) = (k % n, k / n);
        [(1, 0), (0, 1), (1, 1), (1, -1)]
            .into_iter()
            .filter(move |&(dx, dy)| inside(x + dx, y + dy))
            .map(move |(dx, dy)| (at(x, y), at(x + dx, y + dy)))
    });
    !normals.contains(&DVec3::ZERO)
        && pairs.all(|(i, j)| {
            let moved = points[j] - points[i];
            (normals[j] - normals[i]).dot(moved) >= -1e-9 * moved.length()
        })
}

/// The shell of `surface`, the plan's `k`th, of `solid`.
fn shell(k: u32, surface: &super::Surface, solid: &Solid) -> Option<Shell> {
    let radius = solid.bounds().radius;
    let outward = outward(surface, solid);
    let mut scratch = Vec::new();
    let least = if outward == 0.0 { 0 } else { MIN_SQUARES };
    let [na, nb] = surface.cells.map(|c| (c * SHELL_SPLIT).max(least) as usize);
    let [ra, rb] = surface.map.ranges;
    let width = DVec2::new(ra.hi - ra.lo, rb.hi - rb.lo);
    let lo = DVec2::new(ra.lo, rb.lo) - EDGE_TOLERANCE * width;
    let step = (1.0 + 2.0 * EDGE_TOLERANCE) * width / DVec2::new(na as f64, nb as f64);
    let at = |s: f64, r: f64| lo + DVec2::new(s, r) * step;
    let index = |i: usize, j: usize| j * (na + 1) + i;
    let params: Vec<DVec2> = (0..=nb)
        .flat_map(|j| (0..=na).map(move |i| at(i as f64, j as f64)))
        .collect();
    let points: Vec<DVec3> = params
        .iter()
        .map(|p| surface.point(p.x, p.y, &mut scratch))
        .collect();
    if !points.iter().all(|p| p.is_finite()) {
        return None;
    }
    // The unit normal at each grid point: a flat face's plane's (a folded
    // one's vanishes along the fold); where the face's vanishes (a pole,
    // an apex), the one a little inside the range, as the shader nudges;
    // turned as that one is (past a pole, out to the edge tolerance, the
    // parametrisation turns over).
    let centre = at(0.5 * na as f64, 0.5 * nb as f64);
    let mut normal = |p: DVec2| {
        let e = surface.eval(p.x, p.y, &mut scratch);
        e.d_a.cross(e.d_b).normalize_or_zero()
    };
    let normals: Vec<DVec3> = params
        .iter()
        .map(|&p| {
            let inside = normal(p.lerp(centre, 1e-3));
            match (surface.plane, normal(p)) {
                (Some(plane), _) => plane.normal,
                (None, DVec3::ZERO) => inside,
                (None, n) if n.dot(inside) < 0.0 => -n,
                (None, n) => n,
            }
        })
        .collect();
    // How far the face strays from each square's two triangles, and its
    // outward normals there, sampled.
    let corners_of = |i: usize, j: usize| {
        [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)].map(|(i, j)| index(i, j))
    };
    let mut stray = 0.0f64;
    let mut facings = Vec::with_capacity(na * nb);
    let mut bulging = Vec::with_capacity(na * nb);
    let last = (SHELL_SAMPLES - 1) as f64;
    for j in 0..nb {
        for i in 0..na {
            let mut normals = Vec::with_capacity(SHELL_SAMPLES * SHELL_SAMPLES);
            let mut samples = Vec::with_capacity(SHELL_SAMPLES * SHELL_SAMPLES);
            let [p00, p10, p11, p01] = corners_of(i, j).map(|k| points[k]);
            for y in 0..SHELL_SAMPLES {
                for x in 0..SHELL_SAMPLES {
                    let (s, r) = (x as f64 / last, y as f64 / last);
                    let flat = match s >= r {
                        true => p00 + s * (p10 - p00) + r * (p11 - p10),
                        false => p00 + r * (p01 - p00) + s * (p11 - p01),
                    };
                    let ab = at(i as f64 + s, j as f64 + r);
                    let e = surface.eval(ab.x, ab.y, &mut scratch);
                    if !e.point.is_finite() {
                        return None;
                    }
                    stray = stray.max((e.point - flat).length());
                    normals.push(outward * e.d_a.cross(e.d_b).normalize_or_zero());
                    samples.push(e.point);
                }
            }
            bulging.push(bulges(&samples, &normals));
            // A ray may meet a face out past its border (by the edge
            // tolerance) on the side turned away, where it grazes the
            // border: the border's squares are always drawn.
            let border = i == 0 || j == 0 || i + 1 == na || j + 1 == nb;
            facings.push(match border {
                true => Facing::ANY,
                false => facing(&normals),
            });
        }
    }
    let thickness = SHELL_SAFETY * stray + PAD * radius;
    let (points, normals, facings, bulging) = (&points, &normals, &facings, &bulging);
    let prisms = (0..nb)
        .flat_map(|j| (0..na).map(move |i| (i, j)))
        .map(|(i, j)| {
            let corners = corners_of(i, j);
            let middle = corners.iter().map(|&k| points[k]).sum::<DVec3>() / 4.0;
            let side = corners
                .iter()
                .flat_map(|&p| {
                    corners
                        .iter()
                        .map(move |&q| (points[p] - points[q]).length())
                })
                .fold(0.0, f64::max);
            // Each corner out along the face square to each of its two
            // sides (away from the square), so that each side moves out
            // by the thickness or more.
            let out: [DVec3; 4] = std::array::from_fn(|c| {
                let (k, n) = (corners[c], normals[corners[c]]);
                [corners[(c + 1) % 4], corners[(c + 3) % 4]]
                    .into_iter()
                    .map(|q| {
                        let square = n.cross(points[q] - points[k]).normalize_or_zero();
                        let away = 0.5 * (points[q] + points[k]) - middle;
                        square * square.dot(away).signum()
                    })
                    .sum()
            });
            let sheet = |side: f64| {
                std::array::from_fn(|c| {
                    let k = corners[c];
                    points[k] + thickness * (side * normals[k] + out[c])
                })
            };
            let sheets = [sheet(1.0), sheet(-1.0)];
            let facing = facings[j * na + i];
            // The sheet on the outward side: pushed along the normals where
            // they turn as the outward ones do.
            let lift: DVec3 = (0..4).map(|c| sheets[0][c] - sheets[1][c]).sum();
            let prism = Prism {
                sheets,
                params: corners.map(|k| params[k]),
                reach: 2.0 * side + 2.0 * thickness,
                facing,
                bulges: bulging[j * na + i],
                // A ray from outside meets the face at its nearest root
                // from the side its outward normal points to, through the
                // sheet the prisms' outer sheets make together (each pushed
                // out past its square's sides, so neighbours overlap): a
                // prism's sides lie inside its neighbours', and a ray that
                // crosses the inner sheet towards the face comes from the
                // solid's side of it, having met the boundary nearer. But
                // near the face's border, the prism a ray enters may lead
                // Newton to the surface's continuation past the border (a
                // root off the face: a miss) while the ray's root lies in a
                // square it enters through a side, and the sheets reach
                // past the border; and a folded face's rays (a facing of
                // any direction, as at the border) meet it from either
                // side. There all of the prism is drawn.
                outer: (facing != Facing::ANY
                    && [i, j]
                        .into_iter()
                        .zip([na, nb])
                        .all(|(k, n)| k >= WALL_RING && k + WALL_RING < n))
                .then_some(if lift.dot(facing.axis) > 0.0 { 0 } else { 1 }),
            };
            // Its triangles face out (anticlockwise seen from outside)
            // where the sheet pushed along the normal is the outer one,
            // a positive volume; else the two change places.
            match prism.volume() < 0.0 {
                true => Prism {
                    sheets: [prism.sheets[1], prism.sheets[0]],
                    outer: prism.outer.map(|sheet| 1 - sheet),
                    ..prism
                },
                false => prism,
            }
        })
        .collect();
    Some(Shell {
        surface: k,
        squares: [na, nb],
        prisms,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points of `surface` on an n × n grid over its range, out past its
    /// edges by the edge tolerance, with their parameters (those where it
    /// is finite).
    fn samples(surface: &super::super::Surface, n: usize) -> Vec<(DVec2, DVec3)> {
        let [ra, rb] = surface.map.ranges;
        let slack = [ra.hi - ra.lo, rb.hi - rb.lo].map(|w| EDGE_TOLERANCE * w);
        let mut scratch = Vec::new();
        (0..n * n)
            .filter_map(|s| {
                let x = [(s % n) as f64, (s / n) as f64].map(|c| c / (n - 1) as f64);
                let a = ra.lo - slack[0] + x[0] * (ra.hi - ra.lo + 2.0 * slack[0]);
                let b = rb.lo - slack[1] + x[1] * (rb.hi - rb.lo + 2.0 * slack[1]);
                let point = surface.point(a, b, &mut scratch);
                point.is_finite().then_some((DVec2::new(a, b), point))
            })
            .collect()
    }

    /// A bilinear face's points, sampled densely out to the edge tolerance
    /// past its edges, lie in one of its boxes; a fold cell's sphere in its
    /// cube; a plane face's outline is in its plane, around it; on every
    /// example.
    #[test]
    fn boxes_hold_their_parts() {
        let mut checked = 0;
        for (path, solid) in crate::example_solids() {
            let radius = solid.bounds().radius;
            let plan = solid.plan();
            let boxes = proxies(plan, radius);
            let outlines = outlines(plan, radius);
            for (k, surface) in plan.surfaces.iter().enumerate() {
                let part = id(k as u32, 0, 0);
                if surface.kind == FaceKind::Bilinear {
                    for (ab, point) in samples(surface, 65) {
                        let held = boxes.iter().any(|p| p.id == part && p.holds(point, 0.0));
                        assert!(
                            held,
                            "{}: surface {k}, M{ab} outside its boxes",
                            path.display()
                        );
                        checked += 1;
                    }
                }
                let Some(outline) = outlines.iter().find(|o| o.id == part) else {
                    continue;
                };
                let n = outline.polygon.normal.normalize();
                for (corner, outer) in surface.corners.iter().zip(outline.corners) {
                    let off = n.dot(outer - *corner);
                    assert!(off.abs() <= 1e-9 * radius, "{}: {off}", path.display());
                    let inside = outline
                        .polygon
                        .edges
                        .iter()
                        .all(|&(i, d)| outer.dot(i) >= d);
                    let collapsed = outline.polygon.edges.iter().any(|&(i, _)| i == DVec3::ZERO);
                    assert!(
                        !inside || collapsed,
                        "{}: an outline corner inside",
                        path.display()
                    );
                }
            }
            for (c, cell) in plan.fold.iter().flat_map(|f| &f.cells).enumerate() {
                let part = id(FOLD_FACE as u32, c as u32, 0);
                let cube = boxes.iter().find(|p| p.id == part).expect("a cube a cell");
                for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
                    for side in [-1.0, 1.0] {
                        let point = cell.sphere.center + side * cell.sphere.radius * axis;
                        assert!(cube.holds(point, 0.0), "{}: fold cell {c}", path.display());
                    }
                }
            }
        }
        assert!(checked > 10_000, "only {checked} points checked");
    }

    /// How many times the closed surface `faces` winds round `x` (the sum
    /// of the solid angles its triangles span, over 4π): ±1 inside, 0
    /// outside.
    pub(super) fn winding(x: DVec3, faces: &[[DVec3; 3]]) -> f64 {
        let angle: f64 = faces
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|p| p - x);
                let (la, lb, lc) = (a.length(), b.length(), c.length());
                let numerator = a.dot(b.cross(c));
                let denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
                2.0 * numerator.atan2(denominator)
            })
            .sum();
        angle / (4.0 * std::f64::consts::PI)
    }

    /// Every curved and flat face's points, sampled at twice the density
    /// and between the samples its shell was measured at, out to the edge
    /// tolerance past its edges, lie inside the prism of their grid square
    /// (past a pole, across it: inside another's), and their outward
    /// normals within the prism's cone, on every example.
    #[test]
    fn shells_hold_their_faces() {
        let mut checked = 0;
        for (path, solid) in crate::example_solids() {
            let plan = solid.plan();
            let shells = shells(&solid).expect("every example's faces are finite");
            for shell in &shells {
                let surface = &plan.surfaces[shell.surface as usize];
                let [na, nb] = shell.squares;
                let lo = shell.prisms[0].params[0];
                let step = shell.prisms[0].params[2] - lo;
                let n = 2 * (SHELL_SAMPLES - 1) * na.max(nb) + 3;
                let inside = |prism: &Prism, x: DVec3| winding(x, &prism.faces()).abs() > 0.5;
                let outward = outward(surface, &solid);
                let mut scratch = Vec::new();
                for (ab, point) in samples(surface, n) {
                    let square = ((ab - lo) / step).floor();
                    let (i, j) = (
                        (square.x as usize).min(na - 1),
                        (square.y as usize).min(nb - 1),
                    );
                    let own = &shell.prisms[j * na + i];
                    // Its outward normal is in its square's cone.
                    let e = surface.eval(ab.x, ab.y, &mut scratch);
                    let normal = outward * e.d_a.cross(e.d_b).normalize_or_zero();
                    let angle = normal.dot(own.facing.axis).clamp(-1.0, 1.0).acos();
                    assert!(
                        own.facing == Facing::ANY || angle <= own.facing.spread,
                        "{}: surface {}, M{ab}'s normal {angle} from its prism's axis",
                        path.display(),
                        shell.surface
                    );
                    let held = inside(own, point) || shell.prisms.iter().any(|p| inside(p, point));
                    assert!(
                        held,
                        "{}: surface {}, M{ab} outside its shell",
                        path.display(),
                        shell.surface
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 100_000, "only {checked} points checked");
    }

    /// The ball's outward normals point away from its centre; a folded
    /// solid's faces have none.
    #[test]
    fn outward_normals_face_out() {
        let solids = crate::example_solids();
        let named = |name: &str| &solids.iter().find(|(p, _)| p.ends_with(name)).unwrap().1;
        let ball = named("ball.tpps");
        let sphere = ball
            .plan()
            .surfaces
            .iter()
            .find(|s| s.kind == FaceKind::Curved)
            .unwrap();
        let e = sphere.eval(1.0, 2.0, &mut Vec::new());
        let out = outward(sphere, ball) * e.d_a.cross(e.d_b);
        assert!(out.dot(e.point - ball.bounds().center) > 0.0);
        let folded = named("folded-sheet.tpps");
        assert!(folded
            .plan()
            .surfaces
            .iter()
            .all(|s| outward(s, folded) == 0.0));
    }

    /// Where only a prism's outer sheet is drawn, it is the one farther
    /// from the ball's centre; the prisms by a face's border, and all of a
    /// folded face's, are drawn whole.
    #[test]
    fn only_outer_sheets_are_drawn_inside_a_face() {
        let solids = crate::example_solids();
        let named = |name: &str| &solids.iter().find(|(p, _)| p.ends_with(name)).unwrap().1;
        let ball = named("ball.tpps");
        let centre = ball.bounds().center;
        let made = shells(ball).unwrap();
        let [shell] = made.as_slice() else {
            panic!("the ball has one curved face");
        };
        let [na, nb] = shell.squares;
        let mut opened = 0;
        for (k, prism) in shell.prisms.iter().enumerate() {
            let (i, j) = (k % na, k / na);
            let inside = [i, j]
                .into_iter()
                .zip([na, nb])
                .all(|(k, n)| k >= WALL_RING && k + WALL_RING < n);
            let Some(outer) = prism.outer else {
                assert!(!inside || prism.facing == Facing::ANY, "square ({i}, {j})");
                continue;
            };
            assert!(inside, "square ({i}, {j})");
            let reach =
                |sheet: &[DVec3; 4]| sheet.iter().map(|c| (*c - centre).length()).sum::<f64>();
            assert!(reach(&prism.sheets[outer]) > reach(&prism.sheets[1 - outer]));
            opened += 1;
        }
        assert!(
            opened > shell.prisms.len() / 2,
            "{opened} of {}",
            shell.prisms.len()
        );
        let folded = named("folded-sheet.tpps");
        let all = shells(folded).into_iter().flatten().flat_map(|s| s.prisms);
        assert!(all.into_iter().all(|p| p.outer.is_none()));
    }

    /// Prisms bulge where the face is convex seen from outside: the ball's
    /// sphere but at its poles, the cylinder sector's outer wall; not its
    /// inner wall (a hollow), nor the torus sector's side nearest its axis
    /// (a saddle), whose far side bulges.
    #[test]
    fn prisms_bulge_where_the_face_is_convex() {
        let solids = crate::example_solids();
        let shells_of = |name: &str| {
            let solid = &solids.iter().find(|(p, _)| p.ends_with(name)).unwrap().1;
            (solid.bounds().center, shells(solid).unwrap())
        };
        let share = |prisms: &[&Prism]| {
            prisms.iter().filter(|p| p.bulges).count() as f64 / prisms.len() as f64
        };
        let (_, ball) = shells_of("ball.tpps");
        let sphere: Vec<&Prism> = ball[0].prisms.iter().collect();
        assert!(share(&sphere) > 0.9, "the sphere: {}", share(&sphere));
        // The sector's walls are u = 0 (radius 1) and u = 1 (radius 2).
        let (_, sector) = shells_of("cylinder-sector.tpps");
        let wall = |radius: f64| -> Vec<&Prism> {
            let on = |p: &&Prism| {
                let radii = p.sheets[0].map(|c| c.truncate().length());
                radii.iter().all(|r| (r - radius).abs() < 0.02)
            };
            sector
                .iter()
                .flat_map(|s| s.prisms.iter().filter(on))
                .collect()
        };
        assert_eq!(share(&wall(2.0)), 1.0, "the outer wall");
        assert_eq!(share(&wall(1.0)), 0.0, "the inner wall");
        // The torus sector's tube about its centre circle: its side facing
        // the axis is a saddle.
        let (_, torus) = shells_of("torus-sector.tpps");
        // Its tube, not its end caps (discs).
        let tube = torus.iter().max_by_key(|s| s.prisms.len()).unwrap();
        let tube: Vec<&Prism> = tube.prisms.iter().collect();
        let axis_distance = |p: &&&Prism| p.sheets[0][0].truncate().length();
        let mut by_distance = tube.clone();
        by_distance.sort_by(|a, b| axis_distance(&a).total_cmp(&axis_distance(&b)));
        let tenth = by_distance.len() / 10;
        assert_eq!(share(&by_distance[..tenth]), 0.0, "nearest the axis");
        assert!(
            share(&by_distance[by_distance.len() - tenth..]) > 0.9,
            "farthest"
        );
    }
}
