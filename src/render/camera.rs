//! The one camera every renderer uses, and the default view that frames a
//! solid.
//!
//! k = normalize(T − E), i = normalize(k × up), j = i × k, with `up` the
//! world's vertical (z by default, as in the paper's solids and in CAD).
//! The ray through pixel (c, r) of a W×H image (row 0 at the top) has the
//! direction normalize(i·x + j·y + k·f), x = (c + 0.5 − W/2)/H,
//! y = (H/2 − r − 0.5)/H. The paper takes i = up × k, which mirrors the
//! image; this keeps the solid's handedness.

use crate::geom::{DVec2, DVec3};
use crate::solid::{Bounds, Solid};

/// The picture's size in pixels where none is given (the command line's
/// `--width` and `--height`, and the size a page is framed for).
pub const DEFAULT_SIZE: (u32, u32) = (800, 600);
/// The paper's focal length: a vertical field of view of 2·atan(1/2).
pub const DEFAULT_FOCAL: f64 = 1.0;
/// The world's vertical by default: z, as the paper's solids (and CAD and
/// BIM models) have it.
pub const DEFAULT_UP: DVec3 = DVec3::Z;
/// The azimuths θ a default view tries, in degrees from the front (−y when
/// z is up) towards the right (+x): front right, front left, back right,
/// back left. It takes the first from which the most faces show (a
/// tetrahedron seen from where it shows a single face looks flat).
pub const DEFAULT_AZIMUTHS_DEG: [f64; 4] = [45.0, -45.0, 135.0, -135.0];
/// A face shows from a direction when it has this share of the solid's
/// visible projected area.
const SHOWN_SHARE: f64 = 0.05;
/// Samples per face side of the faces' area vectors.
const AREA_SAMPLES: usize = 8;
/// The default angle φ of the eye down from the vertical, in degrees.
pub const DEFAULT_PHI_DEG: f64 = 60.0;
/// An orbit around the bounding sphere keeps the eye this many radii from
/// its centre (the accuracy harness's views).
pub const DEFAULT_DISTANCE_FACTOR: f64 = 2.5;
/// The share of the image (its height, or its width where that is less)
/// the solid spans in a framed view.
pub const FRAME_FILL: f64 = 0.8;
/// The narrowest and widest vertical field of view, in degrees, a camera
/// takes: outside, the picture is a point or everything behind the eye.
pub const FOV_RANGE_DEG: (f64, f64) = (0.1, 179.0);

/// How a viewer's drag turns its orbit: degrees of θ (across) and φ (up
/// and down) per pixel the pointer moves.
pub const ORBIT_DEGREES_PER_PIXEL: f64 = 0.4;
/// The range φ keeps while a viewer orbits, in degrees: off the vertical,
/// where the image's up would turn over.
pub const ORBIT_PHI_RANGE_DEG: (f64, f64) = (1.0, 179.0);
/// One step of a viewer's wheel (a line) brings the eye this factor of
/// its distance nearer.
pub const ZOOM_PER_STEP: f64 = 0.9;
/// The pixels of a wheel's pixel-precise scroll that make one step.
pub const WHEEL_PIXELS_PER_STEP: f64 = 40.0;
/// A viewer's `[` and `]` move the section plane by this fraction of the
/// solid's bounding radius.
pub const SECTION_STEP: f64 = 0.02;

/// A pinhole camera: its eye, the point it looks at, the world's vertical,
/// its focal length and the image size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The eye's position, in the solid's coordinates.
    pub eye: DVec3,
    /// The point the eye looks at, seen at the image's centre.
    pub target: DVec3,
    /// The world's vertical (unit), seen upright in the image.
    pub up: DVec3,
    /// The distance from the eye to the image plane, in image heights.
    pub focal: f64,
    /// The image width in pixels.
    pub width: u32,
    /// The image height in pixels.
    pub height: u32,
}

/// The camera's orthonormal frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Unit vector towards the image's right (i).
    pub right: DVec3,
    /// Unit vector towards the image's top (j).
    pub up: DVec3,
    /// Unit vector from the eye towards the target (k).
    pub forward: DVec3,
}

impl Frame {
    /// The frame of an eye looking along `forward` (unit) with the world's
    /// vertical `up` (unit) upright; looking along the vertical itself,
    /// right is the orbit's side axis.
    pub fn looking(forward: DVec3, up: DVec3) -> Frame {
        let mut right = forward.cross(up);
        if right.length() < 1e-12 {
            right = OrbitAxes::new(up).side;
        }
        let right = right.normalize();
        Frame {
            right,
            up: right.cross(forward),
            forward,
        }
    }

    /// A direction given in this frame's (right, up, back towards the eye)
    /// components, in the solid's coordinates (unit).
    pub fn to_world(&self, components: [f64; 3]) -> DVec3 {
        let [r, u, b] = components;
        (self.right * r + self.up * u - self.forward * b).normalize()
    }
}

/// The axes of an orbit about a vertical: the vertical `up`, the
/// horizontal `front` that θ = 0 faces, and `side` = up × front, where
/// θ = 90° is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitAxes {
    /// The vertical, unit.
    pub up: DVec3,
    /// Where the eye is at θ = 0: −y, or +z when the vertical is ±y (so a
    /// y-up orbit is the paper's), unit and horizontal.
    pub front: DVec3,
    /// up × front, where the eye is at θ = 90°.
    pub side: DVec3,
}

impl OrbitAxes {
    /// The axes about `up` (any non-zero length).
    pub fn new(up: DVec3) -> OrbitAxes {
        let up = up.normalize();
        let reference = if up.cross(DVec3::NEG_Y).length() > 1e-6 {
            DVec3::NEG_Y
        } else {
            DVec3::Z
        };
        let front = (reference - reference.dot(up) * up).normalize();
        OrbitAxes {
            up,
            front,
            side: up.cross(front),
        }
    }

    /// The unit direction from the orbit's centre to the eye at azimuth θ
    /// and angle φ from the vertical, in degrees.
    pub fn direction(&self, theta_deg: f64, phi_deg: f64) -> DVec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        p.sin() * (t.cos() * self.front + t.sin() * self.side) + p.cos() * self.up
    }
}

/// The focal length for a vertical field of view in degrees.
pub fn focal_for_fov(fov_deg: f64) -> f64 {
    0.5 / (0.5 * fov_deg.to_radians()).tan()
}

/// Why a view cannot show anything.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ViewError {
    /// A number of the view is infinite or not a number.
    #[error("{what} must be a finite number, got {value}")]
    NotFinite {
        /// Which number.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The orbit radius is not positive.
    #[error("the distance must be positive, got {0}")]
    Distance(f64),
    /// The field of view is a point or wraps behind the eye.
    #[error("the field of view must lie in {}..{} degrees, got {}", FOV_RANGE_DEG.0, FOV_RANGE_DEG.1, .0)]
    FieldOfView(f64),
    /// The eye sits on the point it looks at.
    #[error("the eye is at the point it looks at: it has no direction to look in")]
    EyeAtTarget,
    /// The vertical has no direction.
    #[error("the up direction must not be zero")]
    Up,
    /// A standalone shader takes its eye from the mouse.
    #[error("a standalone shader orbits the solid: set --theta, --phi and --distance, not --eye")]
    StandaloneEye,
}

/// A view as a user asks for it: every part left out takes the default,
/// which frames the solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The eye's position; on the orbit when absent.
    pub eye: Option<DVec3>,
    /// The point looked at; when absent, the one that centres the solid
    /// in the image.
    pub target: Option<DVec3>,
    /// The world's vertical, which the orbit turns about and the image
    /// shows upright (any non-zero length).
    pub up: DVec3,
    /// The orbit's azimuth about the vertical, in degrees (see
    /// [`OrbitAxes`]); when absent, the one of [`DEFAULT_AZIMUTHS_DEG`]
    /// that shows the most faces.
    pub theta_deg: Option<f64>,
    /// The orbit's angle down from the vertical, in degrees.
    pub phi_deg: f64,
    /// Orbit radius; when absent, the one at which the solid spans
    /// [`FRAME_FILL`] of the image.
    pub distance: Option<f64>,
    /// The focal length, in image heights.
    pub focal: f64,
}

impl Default for View {
    fn default() -> View {
        View {
            eye: None,
            target: None,
            up: DEFAULT_UP,
            theta_deg: None,
            phi_deg: DEFAULT_PHI_DEG,
            distance: None,
            focal: DEFAULT_FOCAL,
        }
    }
}

impl View {
    /// A view's numbers are finite, its distance positive, its field of
    /// view open and its eye away from its target: or the reason not.
    pub fn validate(&self) -> Result<(), ViewError> {
        let finite = |what, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(ViewError::NotFinite { what, value })
            }
        };
        finite("theta", self.theta())?;
        finite("phi", self.phi_deg)?;
        for (what, point) in [("eye", self.eye), ("target", self.target)] {
            if let Some(p) = point {
                for c in p.to_array() {
                    finite(what, c)?;
                }
            }
        }
        if let Some(d) = self.distance {
            finite("distance", d)?;
            if d <= 0.0 {
                return Err(ViewError::Distance(d));
            }
        }
        let fov = 2.0 * (0.5 / self.focal).atan().to_degrees();
        if !self.focal.is_finite() || !(FOV_RANGE_DEG.0..=FOV_RANGE_DEG.1).contains(&fov) {
            return Err(ViewError::FieldOfView(fov));
        }
        if !self.up.is_finite() || self.up.length() < 1e-12 {
            return Err(ViewError::Up);
        }
        if let (Some(eye), Some(target)) = (self.eye, self.target) {
            if (eye - target).length() <= 1e-12 * eye.length().max(1.0) {
                return Err(ViewError::EyeAtTarget);
            }
        }
        Ok(())
    }

    /// [`View::validate`], and for a solid (or scene) within `bounds`: an
    /// eye given without a target must not sit on the centre it then looks
    /// at.
    pub fn validate_for(&self, bounds: &Bounds) -> Result<(), ViewError> {
        self.validate()?;
        match (self.eye, self.target) {
            (Some(eye), None) if (eye - bounds.center).length() <= 1e-12 * bounds.radius => {
                Err(ViewError::EyeAtTarget)
            }
            _ => Ok(()),
        }
    }

    /// The camera for `solids` (one, or a scene's, seen together) and an
    /// image of this size: where the view leaves the target or the
    /// distance out, framed on all their samples, the azimuth chosen for
    /// all their faces.
    pub fn camera(&self, solids: &[&Solid], width: u32, height: u32) -> Camera {
        let (samples, bounds) = framing(solids);
        self.with_azimuth(solids)
            .camera_framing(&samples, &bounds, width, height)
    }

    /// The view's azimuth, the first default where it gives none.
    fn theta(&self) -> f64 {
        self.theta_deg.unwrap_or(DEFAULT_AZIMUTHS_DEG[0])
    }

    /// This view with its azimuth decided: where it gives none, the first
    /// of [`DEFAULT_AZIMUTHS_DEG`] from which the most of the boundary
    /// faces of `solids` show.
    pub fn with_azimuth(&self, solids: &[&Solid]) -> View {
        if self.theta_deg.is_some() {
            return *self;
        }
        let areas: Vec<Vec<DVec3>> = solids.iter().flat_map(|s| area_vectors(s)).collect();
        let axes = OrbitAxes::new(self.up);
        let shown = |theta: f64| {
            let toward_eye = axes.direction(theta, self.phi_deg);
            let seen: Vec<f64> = areas
                .iter()
                .map(|face| face.iter().map(|a| a.dot(toward_eye).max(0.0)).sum())
                .collect();
            let total: f64 = seen.iter().sum();
            seen.iter().filter(|&&a| a > SHOWN_SHARE * total).count()
        };
        // The first of the most: `max_by_key` keeps the last of equals.
        let best = DEFAULT_AZIMUTHS_DEG
            .iter()
            .rev()
            .max_by_key(|&&theta| shown(theta))
            .copied();
        View {
            theta_deg: best,
            ..*self
        }
    }

    /// The camera framing `points` (the solid's samples), within `bounds`.
    pub fn camera_framing(
        &self,
        points: &[DVec3],
        bounds: &Bounds,
        width: u32,
        height: u32,
    ) -> Camera {
        let up = self.up.normalize();
        let (eye, target) = match self.eye {
            Some(eye) => (eye, self.target.unwrap_or(bounds.center)),
            None => {
                let (target, distance) = self.fit(points, bounds, width, height);
                let back = OrbitAxes::new(up).direction(self.theta(), self.phi_deg);
                (target + distance * back, target)
            }
        };
        Camera {
            eye,
            target,
            up,
            focal: self.focal,
            width,
            height,
        }
    }

    /// The orbit's target and radius: the view's where it gives them, else
    /// the ones that centre `points` in the image and make them span
    /// [`FRAME_FILL`] of it.
    pub fn fit(&self, points: &[DVec3], bounds: &Bounds, width: u32, height: u32) -> (DVec3, f64) {
        let axes = OrbitAxes::new(self.up);
        let back = axes.direction(self.theta(), self.phi_deg);
        let frame = Frame::looking(-back, axes.up);
        let centre = self.target.unwrap_or(bounds.center);
        if points.is_empty() {
            let distance = DEFAULT_DISTANCE_FACTOR * bounds.radius;
            return (centre, self.distance.unwrap_or(distance));
        }
        // Each point as (right, up, depth beyond the target's plane).
        let local: Vec<DVec3> = points
            .iter()
            .map(|p| {
                let d = *p - centre;
                DVec3::new(d.dot(frame.right), d.dot(frame.up), d.dot(frame.forward))
            })
            .collect();
        let aspect = width as f64 / height.max(1) as f64;
        let half = 0.5 * FRAME_FILL * DVec2::new(aspect, 1.0);
        let f = self.focal;
        let nearest = local.iter().map(|p| -p.z).fold(f64::MIN, f64::max);
        // The least distance at which every point, seen from the target
        // moved by `shift`, projects inside the framed part of the image
        // (and lies in front of the eye).
        let distance_for = |shift: DVec2| {
            let fitted = local
                .iter()
                .map(|p| {
                    let x = (p.x - shift.x).abs() * f / half.x;
                    let y = (p.y - shift.y).abs() * f / half.y;
                    x.max(y) - p.z
                })
                .fold(f64::MIN, f64::max);
            fitted.max(nearest + 0.05 * bounds.radius)
        };
        let mut shift = DVec2::ZERO;
        if self.target.is_none() {
            // Centre the extent across the view, then correct for
            // perspective: nearer points project larger.
            let (lo, hi) = local.iter().fold(
                (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN)),
                |(lo, hi), p| (lo.min(p.truncate()), hi.max(p.truncate())),
            );
            shift = 0.5 * (lo + hi);
            // A given distance may put the eye among the samples: then the
            // perspective has no centre, and the extent's is kept.
            let inside = self
                .distance
                .is_some_and(|d| d <= nearest + 0.05 * bounds.radius);
            for _ in 0..if inside { 0 } else { 3 } {
                let distance = self.distance.unwrap_or_else(|| distance_for(shift));
                let (lo, hi) = local.iter().fold(
                    (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN)),
                    |(lo, hi), p| {
                        let seen = (p.truncate() - shift) / (p.z + distance);
                        (lo.min(seen), hi.max(seen))
                    },
                );
                shift += 0.5 * (lo + hi) * distance;
            }
        }
        let distance = self.distance.unwrap_or_else(|| distance_for(shift));
        (
            centre + frame.right * shift.x + frame.up * shift.y,
            distance,
        )
    }

    /// The same view as an orbit with its target and distance fixed (an
    /// eye it gives is turned into the orbit's angles and radius): what a
    /// viewer turns and zooms.
    pub fn orbiting(&self, solids: &[&Solid], width: u32, height: u32) -> View {
        let camera = self.camera(solids, width, height);
        let axes = OrbitAxes::new(self.up);
        let back = camera.eye - camera.target;
        let distance = back.length();
        let back = back / distance;
        let across = DVec2::new(back.dot(axes.front), back.dot(axes.side));
        View {
            eye: None,
            target: Some(camera.target),
            distance: Some(distance),
            theta_deg: Some(across.y.atan2(across.x).to_degrees()),
            phi_deg: back.dot(axes.up).clamp(-1.0, 1.0).acos().to_degrees(),
            ..*self
        }
    }

    /// What a standalone (ShaderToy) shader starts from: this orbit (its
    /// direction) around the centre of the bounds of `solids` (one, or a
    /// scene's), drawn as `options` say. The mouse turns it every way, so
    /// the eye is far enough for the bounding sphere to fill at most
    /// [`FRAME_FILL`] of the canvas's narrower side from any direction
    /// (the view's own target and distance where it gives them). Its eye
    /// is the mouse's, so a view that fixes it has no standalone form.
    pub fn standalone(
        &self,
        options: &super::RenderOptions,
        solids: &[&Solid],
        width: u32,
        height: u32,
    ) -> Result<crate::shader::StandaloneLook, ViewError> {
        if self.eye.is_some() {
            return Err(ViewError::StandaloneEye);
        }
        self.validate()?;
        let view = self.with_azimuth(solids);
        let (_, bounds) = framing(solids);
        // The tangent of the half angle the sphere may take, against the
        // focal length (both in image heights).
        let half = 0.5 * FRAME_FILL * width.min(height) as f64 / height.max(1) as f64;
        let target = self.target.unwrap_or(bounds.center);
        let distance = self
            .distance
            .unwrap_or(bounds.radius * (1.0 + (self.focal / half).powi(2)).sqrt());
        let axes = OrbitAxes::new(self.up);
        Ok(crate::shader::StandaloneLook {
            theta: view.theta().to_radians(),
            phi: self.phi_deg.to_radians(),
            target,
            up: axes.up,
            front: axes.front,
            distance,
            focal: self.focal,
            ambient: options.style.ambient,
            color: options.style.color,
            background: options.style.background,
            samples: options.samples,
        })
    }
}

/// What frames several solids together: all their samples, and the
/// bounds around them.
pub fn framing(solids: &[&Solid]) -> (Vec<DVec3>, Bounds) {
    let samples: Vec<DVec3> = solids
        .iter()
        .flat_map(|s| s.samples().iter().copied())
        .collect();
    let bounds = Bounds::of_points(&samples);
    (samples, bounds)
}

/// The area vectors of each boundary face of `solid`, facing out: the
/// outward normal times the area, at the centres of an
/// [`AREA_SAMPLES`]² grid over the face.
fn area_vectors(solid: &Solid) -> Vec<Vec<DVec3>> {
    let tape = crate::expr::Tape::new(solid.graph(), &solid.point_and_jacobian());
    let (mut scratch, mut out) = (Vec::new(), [0.0; 12]);
    let n = AREA_SAMPLES;
    crate::plan::BoundaryPlan::of(solid)
        .boundary()
        .map(|surface| {
            let map = &surface.map;
            let cell = map.ranges[0].width() * map.ranges[1].width() / (n * n) as f64;
            (0..n * n)
                .filter_map(|i| {
                    let at = (
                        ((i % n) as f64 + 0.5) / n as f64,
                        ((i / n) as f64 + 0.5) / n as f64,
                    );
                    tape.eval_into(map.at(at.0, at.1), &mut scratch, &mut out);
                    let column = |k: usize| DVec3::from_slice(&out[3 + 3 * k..6 + 3 * k]);
                    let [a, b] = map.free.map(|p| column(p as usize));
                    let normal = a.cross(b);
                    // Out of the solid: along ∂M/∂(fixed) at its range's
                    // end, against it at its start.
                    let along = normal.dot(column(map.fixed as usize)).signum();
                    let end = if surface.face.end == crate::solid::End::Hi {
                        1.0
                    } else {
                        -1.0
                    };
                    Some(normal * along * end * cell).filter(|v| v.is_finite())
                })
                .collect()
        })
        .collect()
}

impl Camera {
    /// The default view of a solid: from above (φ = 60°, z up) at the
    /// front azimuth that shows most of it, framed.
    pub fn default_for(solid: &Solid, width: u32, height: u32) -> Camera {
        View::default().camera(&[solid], width, height)
    }

    /// The camera's orthonormal frame.
    pub fn frame(&self) -> Frame {
        Frame::looking((self.target - self.eye).normalize(), self.up)
    }

    /// The ray direction through a position in pixel coordinates (the
    /// centre of pixel (c, r) is (c + 0.5, r + 0.5)).
    pub fn direction(&self, frame: &Frame, px: f64, py: f64) -> DVec3 {
        let h = self.height as f64;
        let x = (px - 0.5 * self.width as f64) / h;
        let y = (0.5 * h - py) / h;
        (frame.right * x + frame.up * y + frame.forward * self.focal).normalize()
    }

    /// The pixel position a point projects to, if it is in front of the eye.
    pub fn project(&self, point: DVec3) -> Option<(f64, f64)> {
        self.project_in(&self.frame(), point)
    }

    /// `project` with the camera's frame made once, for many points.
    pub fn project_in(&self, frame: &Frame, point: DVec3) -> Option<(f64, f64)> {
        let d = point - self.eye;
        let z = d.dot(frame.forward);
        if z <= 0.0 {
            return None;
        }
        let (x, y) = (
            d.dot(frame.right) * self.focal / z,
            d.dot(frame.up) * self.focal / z,
        );
        let h = self.height as f64;
        Some((x * h + 0.5 * self.width as f64, 0.5 * h - y * h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_right_handed_with_x_to_the_right() {
        let cam = Camera {
            eye: DVec3::new(0.0, 0.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            focal: 1.0,
            width: 100,
            height: 100,
        };
        let f = cam.frame();
        assert_eq!(f.right, DVec3::X);
        assert_eq!(f.up, DVec3::Y);
        assert_eq!(f.forward, DVec3::NEG_Z);
    }

    #[test]
    fn fov_of_the_paper_focal_length() {
        let fov = 2.0 * 0.5f64.atan();
        assert!((focal_for_fov(fov.to_degrees()) - 1.0).abs() < 1e-12);
    }

    /// z up: θ = 0 looks from the front (−y), θ = 90° from the right (+x);
    /// y up is the paper's orbit (θ = 0 on +z, 90° on +x).
    #[test]
    fn orbit_axes_face_the_front() {
        let z = OrbitAxes::new(DVec3::Z);
        assert!((z.direction(0.0, 90.0) - DVec3::NEG_Y).length() < 1e-12);
        assert!((z.direction(90.0, 90.0) - DVec3::X).length() < 1e-12);
        assert!((z.direction(0.0, 0.0) - DVec3::Z).length() < 1e-12);
        let y = OrbitAxes::new(DVec3::Y * 3.0);
        assert!((y.direction(0.0, 90.0) - DVec3::Z).length() < 1e-12);
        assert!((y.direction(90.0, 90.0) - DVec3::X).length() < 1e-12);
    }

    /// A cloud of points off the origin ends up centred, spanning the
    /// framed share of the image's height.
    #[test]
    fn fit_centres_and_fills() {
        let points: Vec<DVec3> = (0..=10)
            .flat_map(|i| {
                (0..=10).map(move |j| DVec3::new(10.0 + i as f64, 3.0, 5.0 + 0.5 * j as f64))
            })
            .collect();
        let bounds = Bounds {
            min: DVec3::new(10.0, 3.0, 5.0),
            max: DVec3::new(20.0, 3.0, 10.0),
            center: DVec3::new(15.0, 3.0, 7.5),
            radius: 6.0,
        };
        let camera = View::default().camera_framing(&points, &bounds, 200, 100);
        let projected: Vec<(f64, f64)> = points.iter().filter_map(|p| camera.project(*p)).collect();
        assert_eq!(projected.len(), points.len());
        let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
        for (x, y) in projected {
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        let centre = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
        assert!(
            (centre.0 - 100.0).abs() < 1.0 && (centre.1 - 50.0).abs() < 1.0,
            "{centre:?}"
        );
        let span = ((hi.0 - lo.0) / 200.0).max((hi.1 - lo.1) / 100.0);
        assert!((span - FRAME_FILL).abs() < 0.01, "{span}");
    }

    /// A given distance that puts the eye inside the solid keeps the
    /// target on the solid (points behind the eye do not project).
    #[test]
    fn a_short_distance_keeps_the_target() {
        let solid = crate::check_source("M = (4*u, 4*v, 5*w)").unwrap().solid;
        let view = View {
            distance: Some(1.0),
            ..View::default()
        };
        let camera = view.camera(&[&solid], 80, 60);
        let bounds = solid.bounds();
        assert!(
            (camera.target - bounds.center).length() <= bounds.radius,
            "{camera:?}"
        );
    }

    /// An eye given as a point and the orbit made of it are one camera.
    #[test]
    fn orbiting_keeps_the_camera() {
        let solid = crate::check_source("M = (u, v, w)").unwrap().solid;
        let view = View {
            eye: Some(DVec3::new(3.0, -2.0, 4.0)),
            ..View::default()
        };
        let (a, b) = (
            view.camera(&[&solid], 40, 30),
            view.orbiting(&[&solid], 40, 30),
        );
        let b = b.camera(&[&solid], 40, 30);
        assert!((a.eye - b.eye).length() < 1e-9 && (a.target - b.target).length() < 1e-9);
    }

    #[test]
    fn impossible_views_are_refused() {
        let refused = |view: View| view.validate().unwrap_err();
        let base = View::default();
        assert!(base.validate().is_ok());
        for fov in [0.0, 180.0] {
            let focal = focal_for_fov(fov);
            assert!(matches!(
                refused(View { focal, ..base }),
                ViewError::FieldOfView(_)
            ));
        }
        for d in [0.0, -1.0] {
            assert_eq!(
                refused(View {
                    distance: Some(d),
                    ..base
                }),
                ViewError::Distance(d)
            );
        }
        assert!(matches!(
            refused(View {
                distance: Some(f64::INFINITY),
                ..base
            }),
            ViewError::NotFinite { .. }
        ));
        assert!(matches!(
            refused(View {
                theta_deg: Some(f64::NAN),
                ..base
            }),
            ViewError::NotFinite { .. }
        ));
        assert_eq!(
            refused(View {
                eye: Some(DVec3::ONE),
                target: Some(DVec3::ONE),
                ..base
            }),
            ViewError::EyeAtTarget
        );
        assert_eq!(
            refused(View {
                up: DVec3::ZERO,
                ..base
            }),
            ViewError::Up
        );
    }
}
