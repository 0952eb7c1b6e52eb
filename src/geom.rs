//! The geometry every stage shares, on glam's f64 vectors: rays, spheres,
//! planes and one 3×3 solve. Points and directions are [`DVec3`]; the
//! renderers' f32 side is the GPU's.

use glam::DVec4;
pub use glam::{DMat3, DMat4, DVec2, DVec3};

/// A ray `origin + t dir`; `dir` is a unit vector where a renderer made it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts (t = 0).
    pub origin: DVec3,
    /// The direction: the step per unit of t.
    pub dir: DVec3,
}

impl Ray {
    /// The ray from `origin` along `dir`.
    pub fn new(origin: DVec3, dir: DVec3) -> Ray {
        Ray { origin, dir }
    }

    /// The point at `t`.
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }
}

/// A ball: what bounds a solid or a part of its boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// The centre.
    pub center: DVec3,
    /// The radius.
    pub radius: f64,
}

impl Sphere {
    /// Where a ray with a unit direction enters (0 when it starts inside)
    /// and leaves the sphere, if it meets it.
    pub fn span(&self, ray: &Ray) -> Option<(f64, f64)> {
        let oc = ray.origin - self.center;
        let b = oc.dot(ray.dir);
        let disc = b * b - (oc.length_squared() - self.radius * self.radius);
        if disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        Some(((-b - s).max(0.0), -b + s))
    }

    /// Whether a ray with a unit direction meets the sphere and enters it
    /// (or starts inside) before `limit` > 0: as [`Sphere::span`], without
    /// its square root (the CPU renderer asks this of every face per ray).
    pub fn entered_before(&self, ray: &Ray, limit: f64) -> bool {
        let oc = ray.origin - self.center;
        let b = oc.dot(ray.dir);
        let disc = b * b - (oc.length_squared() - self.radius * self.radius);
        // Enters at -b - √disc: before the limit when √disc > -b - limit.
        let margin = -b - limit;
        disc >= 0.0 && (margin < 0.0 || disc > margin * margin)
    }
}

/// Coefficients that make no plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PlaneError {
    /// A coefficient is infinite or not a number.
    #[error("the plane's coefficients must be finite")]
    NotFinite,
    /// a = 0: every point or none satisfies a · p = d.
    #[error("the plane needs x, y or z with a coefficient that is not 0")]
    NoNormal,
}

/// The plane n · p = d with |n| = 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// The unit normal n.
    pub normal: DVec3,
    /// d: the plane's signed distance from the origin along n.
    pub offset: f64,
}

impl Plane {
    /// The plane a · p = d, scaled to a unit normal.
    pub fn new(a: DVec3, d: f64) -> Result<Plane, PlaneError> {
        let len = a.length();
        if !(len.is_finite() && d.is_finite()) {
            return Err(PlaneError::NotFinite);
        }
        if len == 0.0 {
            return Err(PlaneError::NoNormal);
        }
        Ok(Plane {
            normal: a / len,
            offset: d / len,
        })
    }

    /// n · p − d: positive on the side the normal points to.
    pub fn side(&self, p: DVec3) -> f64 {
        self.normal.dot(p) - self.offset
    }

    /// t where a ray meets the plane (not finite when it runs along it).
    pub fn crossing(&self, ray: &Ray) -> f64 {
        -self.side(ray.origin) / self.normal.dot(ray.dir)
    }

    /// The plane as the coordinates that `map` takes into this plane's see
    /// it: the points p with map(p) on this plane, each on the same side.
    pub fn pulled_back(&self, map: &glam::DAffine3) -> Plane {
        // n · (L p + d) = c is (Lᵀ n) · p = c − n · d.
        let normal = map.matrix3.transpose() * self.normal;
        let len = normal.length();
        Plane {
            normal: normal / len,
            offset: (self.offset - self.normal.dot(map.translation)) / len,
        }
    }
}

/// The unit vector along `v`, if it has a direction (longer than 1e-12).
pub fn unit(v: DVec3) -> Option<DVec3> {
    let len = v.length();
    (len > 1e-12).then(|| v / len)
}

/// Solves [c0 c1 c2] x = rhs; None when the matrix is singular to working
/// precision or the solution is not finite. A well-conditioned system (the
/// columns' volume above 1e-6 of the product of their lengths: every step
/// of a Newton that converges) takes Cramer's rule, fewest operations (the
/// CPU renderer solves per Newton step and pixel); any other is eliminated
/// with partial pivoting, where Cramer's rule loses digits.
#[inline]
pub fn solve3(cols: [DVec3; 3], rhs: DVec3) -> Option<DVec3> {
    let [c0, c1, c2] = cols;
    let c12 = c1.cross(c2);
    let det = c0.dot(c12);
    let scale = c0.length_squared() * c1.length_squared() * c2.length_squared();
    if det * det > 1e-12 * scale {
        let x = DVec3::new(rhs.dot(c12), c0.dot(rhs.cross(c2)), c0.dot(c1.cross(rhs))) / det;
        return x.is_finite().then_some(x);
    }
    eliminate(cols, rhs)
}

/// [`solve3`] by Gaussian elimination with partial pivoting (a pivot below
/// 1e-12 of the largest entry is singular), written out for three rows.
fn eliminate(cols: [DVec3; 3], rhs: DVec3) -> Option<DVec3> {
    // Rows [a, b, c | d].
    let mut rows = [0, 1, 2].map(|r| DVec4::new(cols[0][r], cols[1][r], cols[2][r], rhs[r]));
    let size = cols
        .iter()
        .map(|c| c.abs().max_element())
        .fold(0.0f64, f64::max);
    let tiny = 1e-12 * size;
    if size == 0.0 {
        return None;
    }
    let larger = |x: f64, y: f64| x.abs() > y.abs();
    // False for a NaN pivot too.
    let usable = |pivot: f64| pivot.abs() > tiny;
    // Column 0: the largest of the three rows first.
    if larger(rows[1].x, rows[0].x) && !larger(rows[2].x, rows[1].x) {
        rows.swap(0, 1);
    } else if larger(rows[2].x, rows[0].x) {
        rows.swap(0, 2);
    }
    if !usable(rows[0].x) {
        return None;
    }
    // Three divisions in all: each pivot's inverse is reused.
    let [r0, mut r1, mut r2] = rows;
    let inv0 = 1.0 / r0.x;
    r1 -= r0 * (r1.x * inv0);
    r2 -= r0 * (r2.x * inv0);
    // Column 1.
    if larger(r2.y, r1.y) {
        std::mem::swap(&mut r1, &mut r2);
    }
    if !usable(r1.y) {
        return None;
    }
    let inv1 = 1.0 / r1.y;
    r2 -= r1 * (r2.y * inv1);
    if !usable(r2.z) {
        return None;
    }
    let z = r2.w / r2.z;
    let y = (r1.w - r1.z * z) * inv1;
    let x = (r0.w - r0.y * y - r0.z * z) * inv0;
    let x = DVec3::new(x, y, z);
    x.is_finite().then_some(x)
}

/// Two unit directions across a ray's direction `dir`, each at right
/// angles to it and to the other: the ray is where both planes through its
/// origin across them meet.
pub fn across(dir: DVec3) -> [DVec3; 2] {
    let helper = if dir.x.abs() > 0.7 {
        DVec3::Y
    } else {
        DVec3::X
    };
    let dir = dir.normalize();
    let e1 = dir.cross(helper).normalize();
    [e1, dir.cross(e1)]
}

/// A parameter's range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The start of the range.
    pub lo: f64,
    /// The end of the range.
    pub hi: f64,
}

impl Range {
    /// [0, 1], what a parameter spans unless the file says otherwise.
    pub const UNIT: Range = Range { lo: 0.0, hi: 1.0 };

    /// hi − lo.
    pub fn width(self) -> f64 {
        self.hi - self.lo
    }

    /// The point `s` of the way from `lo` to `hi`.
    pub fn lerp(self, s: f64) -> f64 {
        self.lo + s * self.width()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve3_pivots_past_a_zero_diagonal() {
        // Ill-conditioned (a column 1e-9 long) takes the elimination, and
        // still solves it.
        let cols = [DVec3::new(0.0, 1e-9, 0.0), DVec3::X, DVec3::Z];
        let x = solve3(cols, DVec3::new(2.0, 3e-9, 5.0)).unwrap();
        assert!((x - DVec3::new(3.0, 2.0, 5.0)).length() < 1e-6, "{x}");
        // The first column's first entry is 0: without pivoting the
        // elimination divides by it.
        let cols = [DVec3::new(0.0, 1.0, 0.0), DVec3::X, DVec3::Z * 2.0];
        let x = solve3(cols, DVec3::new(3.0, 5.0, 4.0)).unwrap();
        assert_eq!(x, DVec3::new(5.0, 3.0, 2.0));
        assert_eq!(solve3([DVec3::X, DVec3::X, DVec3::Z], DVec3::ONE), None);
    }

    #[test]
    fn a_ray_enters_a_sphere_where_its_span_begins() {
        let sphere = Sphere {
            center: DVec3::new(0.0, 0.0, 5.0),
            radius: 1.0,
        };
        let ray = Ray::new(DVec3::ZERO, DVec3::Z);
        assert_eq!(sphere.span(&ray), Some((4.0, 6.0)));
        assert!(sphere.entered_before(&ray, 4.5));
        assert!(!sphere.entered_before(&ray, 3.5));
        assert_eq!(sphere.span(&Ray::new(DVec3::X * 2.0, DVec3::Z)), None);
    }

    #[test]
    fn planes_have_unit_normals() {
        let p = Plane::new(DVec3::new(3.0, 4.0, 0.0), 10.0).unwrap();
        assert_eq!((p.normal, p.offset), (DVec3::new(0.6, 0.8, 0.0), 2.0));
        assert_eq!(p.crossing(&Ray::new(DVec3::ZERO, DVec3::X)), 2.0 / 0.6);
        assert!(Plane::new(DVec3::ZERO, 1.0).is_err());
    }
}
