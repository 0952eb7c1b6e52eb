//! The shells: around each curved or flat face, a grid of prisms between
//! an inner and an outer sheet that hold the face over each grid square,
//! for the proxies to rasterise; which prisms bulge, and how each faces.

use super::{MIN_SQUARES, PAD, SHELL_SAFETY, SHELL_SAMPLES, SHELL_SPLIT};
use crate::geom::Sphere;
use crate::geom::{DVec2, DVec3};
use crate::plan::{BoundaryPlan, FaceKind};
use crate::solid::Solid;
use crate::tuning::exact_method::EDGE_TOLERANCE;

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
    pub(super) const ANY: Facing = Facing {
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

/// The shells of the curved and flat faces of `plan`, `solid`'s; None
/// where a face's point at its grid is not finite (undefined there: no
/// shell can be made).
pub fn shells(plan: &BoundaryPlan, solid: &Solid) -> Option<Vec<Shell>> {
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
pub(super) fn outward(surface: &crate::plan::Surface, solid: &Solid) -> f64 {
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
pub(super) const FACING_MARGIN: f64 = 0.1;

/// The squares within this many of a face's border keep their sides
/// (`Prism::outer`): a fragment takes a root within its prism's reach,
/// two squares.
pub(super) const WALL_RING: usize = 2;

/// The cone of `normals`, the outward normals sampled over a square (any
/// where a sample has none: an apex, a pole; or the solid folds).
pub(super) fn facing(normals: &[DVec3]) -> Facing {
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
pub(super) fn bulges(points: &[DVec3], normals: &[DVec3]) -> bool {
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
pub(super) fn shell(k: u32, surface: &crate::plan::Surface, solid: &Solid) -> Option<Shell> {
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
