//! The one camera every renderer uses.
//!
//! k = normalize(T − E), i = normalize(k × up), j = i × k with up = (0,1,0).
//! The ray through pixel (c, r) of a W×H image (row 0 at the top) has the
//! direction normalize(i·x + j·y + k·f), x = (c + 0.5 − W/2)/H,
//! y = (H/2 − r − 0.5)/H. The paper takes i = up × k, which mirrors the
//! image; this keeps the solid's handedness.

use crate::geom::DVec3;
use crate::solid::Bounds;

/// The paper's focal length: a vertical field of view of 2·atan(1/2).
pub const DEFAULT_FOCAL: f64 = 1.0;
/// The paper's default azimuth θ of the eye about the vertical axis, in
/// degrees.
pub const DEFAULT_THETA_DEG: f64 = 45.0;
/// The paper's default angle φ of the eye down from the vertical (+y), in
/// degrees.
pub const DEFAULT_PHI_DEG: f64 = 60.0;
/// The default orbit radius, in bounding radii.
pub const DEFAULT_DISTANCE_FACTOR: f64 = 2.5;

/// A pinhole camera: its eye, the point it looks at, its focal length and
/// the image size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The eye's position, in the solid's coordinates.
    pub eye: DVec3,
    /// The point the eye looks at, seen at the image's centre.
    pub target: DVec3,
    /// The distance from the eye to the image plane, in image heights.
    pub focal: f64,
    /// The image width in pixels.
    pub width: u32,
    /// The image height in pixels.
    pub height: u32,
}

/// The camera's orthonormal frame, and the light it carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Unit vector towards the image's right (i).
    pub right: DVec3,
    /// Unit vector towards the image's top (j).
    pub up: DVec3,
    /// Unit vector from the eye towards the target (k).
    pub forward: DVec3,
    /// Towards the light: above, to the left and behind the viewer (as in
    /// the shader), found once per frame rather than per pixel.
    pub light: DVec3,
}

/// Where the eye sits on the paper's orbit around `target`.
pub fn orbit_eye(target: DVec3, theta_deg: f64, phi_deg: f64, distance: f64) -> DVec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    target + distance * DVec3::new(t.sin() * p.sin(), p.cos(), t.cos() * p.sin())
}

/// The focal length for a vertical field of view in degrees.
pub fn focal_for_fov(fov_deg: f64) -> f64 {
    0.5 / (0.5 * fov_deg.to_radians()).tan()
}

/// A view as a user asks for it: every part left out takes the default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The eye's position; on the orbit when absent.
    pub eye: Option<DVec3>,
    /// The point looked at; the centre of the solid's bounding box when
    /// absent.
    pub target: Option<DVec3>,
    /// The orbit's azimuth about the vertical axis through the target, in
    /// degrees (0 on +z).
    pub theta_deg: f64,
    /// The orbit's angle down from the vertical (+y), in degrees.
    pub phi_deg: f64,
    /// Orbit radius; 2.5 bounding radii when absent.
    pub distance: Option<f64>,
    /// The focal length, in image heights.
    pub focal: f64,
}

impl Default for View {
    fn default() -> View {
        View {
            eye: None,
            target: None,
            theta_deg: DEFAULT_THETA_DEG,
            phi_deg: DEFAULT_PHI_DEG,
            distance: None,
            focal: DEFAULT_FOCAL,
        }
    }
}

impl View {
    /// What a standalone (ShaderToy) shader starts from: this orbit around
    /// the solid's centre, drawn as `options` say. Its eye and target are
    /// the mouse's, so a view that fixes either has no standalone form.
    pub fn standalone(
        &self,
        options: &super::RenderOptions,
        bounds: &Bounds,
    ) -> Result<crate::shader::StandaloneLook, String> {
        if self.eye.is_some() || self.target.is_some() {
            return Err("a standalone shader orbits the solid's centre: set --theta, --phi and --distance, not --eye or --target".to_string());
        }
        Ok(crate::shader::StandaloneLook {
            theta: self.theta_deg.to_radians(),
            phi: self.phi_deg.to_radians(),
            distance: self
                .distance
                .unwrap_or(DEFAULT_DISTANCE_FACTOR * bounds.radius),
            focal: self.focal,
            ambient: options.style.ambient,
            color: options.style.color,
            background: options.style.background,
            samples: options.samples,
        })
    }

    /// The camera for a solid with these bounds and an image of this size.
    pub fn camera(&self, bounds: &Bounds, width: u32, height: u32) -> Camera {
        let target = self.target.unwrap_or(bounds.center);
        let distance = self
            .distance
            .unwrap_or(DEFAULT_DISTANCE_FACTOR * bounds.radius);
        Camera {
            eye: self
                .eye
                .unwrap_or_else(|| orbit_eye(target, self.theta_deg, self.phi_deg, distance)),
            target,
            focal: self.focal,
            width,
            height,
        }
    }
}

impl Camera {
    /// The paper's default view of a solid: looking at the centre of its
    /// bounding box from θ = 45°, φ = 60°, 2.5 bounding radii away.
    pub fn default_for(bounds: &Bounds, width: u32, height: u32) -> Camera {
        View::default().camera(bounds, width, height)
    }

    /// The camera's orthonormal frame and light direction; looking straight
    /// up or down, right is +x.
    pub fn frame(&self) -> Frame {
        let forward = (self.target - self.eye).normalize();
        let mut right = forward.cross(DVec3::Y);
        if right.length() < 1e-12 {
            // Looking straight up or down: any horizontal right will do.
            right = DVec3::X;
        }
        let right = right.normalize();
        let up = right.cross(forward);
        let light = (up * 0.6 - right * 0.4 - forward).normalize();
        Frame {
            right,
            up,
            forward,
            light,
        }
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
        let frame = self.frame();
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
}
