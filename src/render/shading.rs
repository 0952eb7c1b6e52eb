//! Shading, as `shade` in `shaders/common.wgsl` does it, for the CPU
//! renderer; the definitions both share are `look`'s.

use super::camera::Frame;
use super::{Image, RenderOptions};
use crate::geom::DVec3;
pub use crate::look::{
    ShadeMode, DEPTH_LOG2_SPAN, EDGE_COLOR, FACE_COLORS, FACE_COLOR_NAMES, FILL_LIGHT, FILL_WEIGHT,
    FOLD_FACE, GAMMA, HEAT_MAX, KEY_LIGHT, KEY_WEIGHT, SECTION_FACE,
};

/// Colours and light, all in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// The solid's colour, RGB.
    pub color: [f64; 3],
    /// The background's colour, RGB.
    pub background: [f64; 3],
    /// The light a face turned away from the light still gets.
    pub ambient: f64,
    /// The direction towards the key light, in the solid's coordinates;
    /// when absent, [`KEY_LIGHT`] in the camera's frame.
    pub light: Option<DVec3>,
}

impl Style {
    /// The unit directions towards the key and the fill light for a camera
    /// with this frame.
    pub fn lights(&self, frame: &Frame) -> [DVec3; 2] {
        let key = self
            .light
            .map_or_else(|| frame.to_world(KEY_LIGHT), DVec3::normalize);
        [key, frame.to_world(FILL_LIGHT)]
    }
}

impl Default for Style {
    /// The paper's copper (205, 127, 50) on grey (204, 204, 204), ambient 0.1.
    fn default() -> Style {
        Style {
            color: [205.0 / 255.0, 127.0 / 255.0, 50.0 / 255.0],
            background: [0.8, 0.8, 0.8],
            ambient: 0.1,
            light: None,
        }
    }
}

/// What a ray found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The ray parameter of the hit (the distance from the eye, for a unit
    /// direction); 1e30 on a miss.
    pub t: f64,
    /// The face index in the paper's order, `SECTION_FACE` on a section's
    /// cut face, or None on a miss.
    pub face: Option<usize>,
    /// The unit normal at the hit, turned towards the viewer.
    pub normal: DVec3,
    /// On the cut face: u, v, w scaled to [0, 1].
    pub params: DVec3,
    /// Newton steps (a closed-form solve counts one) of the `solves` face
    /// systems tried.
    pub iterations: u32,
    /// The face systems tried along the ray.
    pub solves: u32,
}

impl Hit {
    /// No hit: no face, t at 1e30 and no work counted.
    pub const MISS: Hit = Hit {
        t: 1e30,
        face: None,
        normal: DVec3::ZERO,
        params: DVec3::ZERO,
        iterations: 0,
        solves: 0,
    };
}

/// The colour, RGB in [0, 1], of what a ray found, as `options` say, lit
/// by `lights` (key, fill; from [`Style::lights`]).
pub fn shade(hit: &Hit, lights: &[DVec3; 2], options: &RenderOptions) -> DVec3 {
    let (mode, style) = (options.shade, &options.style);
    if mode == ShadeMode::Iterations {
        let scale = options.heat_scale.unwrap_or(HEAT_MAX).max(1);
        let s = (hit.iterations as f64 / scale as f64).clamp(0.0, 1.0);
        return (DVec3::splat(3.0 * s) - DVec3::new(0.0, 1.0, 2.0)).clamp(DVec3::ZERO, DVec3::ONE);
    }
    if mode == ShadeMode::Counts {
        let steps = hit.iterations.min(65535);
        return DVec3::from(
            [steps & 255, steps >> 8, hit.solves.min(255)].map(|c| c as f64 / 255.0),
        );
    }
    if mode == ShadeMode::Ids {
        let depth = (hit.t.max(1e-30).log2() + DEPTH_LOG2_SPAN) / (2.0 * DEPTH_LOG2_SPAN);
        let code = (depth.clamp(0.0, 1.0) * 65535.0).round() as u32;
        let face = hit.face.map_or(0, |f| f as u32 + 1);
        return DVec3::from([face, code >> 8, code & 255].map(|c| c as f64 / 255.0));
    }
    let Some(face) = hit.face else {
        return DVec3::from(style.background);
    };
    // The cut face shows the parameters of its points, unlit.
    if face == SECTION_FACE && mode != ShadeMode::Normals {
        return hit.params;
    }
    match mode {
        ShadeMode::Normals => hit.normal * 0.5 + 0.5,
        ShadeMode::Faces => DVec3::from(FACE_COLORS[face]),
        _ => {
            let [key, fill] = lights;
            let diffuse = KEY_WEIGHT * hit.normal.dot(*key).max(0.0)
                + FILL_WEIGHT * hit.normal.dot(*fill).max(0.0);
            let intensity = style.ambient + (1.0 - style.ambient) * diffuse.min(1.0);
            DVec3::from(style.color) * intensity.powf(GAMMA)
        }
    }
}

/// A pixel of `ShadeMode::Depth`, as the shader's `depth_bytes`: the
/// hit's distance as the little-endian bytes of an f32, +inf on a miss.
pub fn depth_bytes(hit: &Hit) -> [u8; 4] {
    let t = if hit.face.is_some() {
        hit.t as f32
    } else {
        f32::INFINITY
    };
    t.to_le_bytes()
}

/// Draws edge lines into `image`: a pixel whose right or lower neighbour
/// in `ids` (the same view in `ShadeMode::Ids`) sees another face, misses
/// where it hits, or lies more than [`EDGE_DEPTH_JUMP`] farther or nearer:
/// face borders, silhouettes and where a surface passes in front of itself.
pub fn draw_edges(image: &mut Image, ids: &Image) {
    let (w, h) = (ids.width as usize, ids.height as usize);
    let id = |c: usize, r: usize| {
        let i = 4 * (r * w + c);
        let p = &ids.rgba[i..i + 3];
        (p[0], (p[1] as u32) << 8 | p[2] as u32)
    };
    // EDGE_DEPTH_JUMP in the ids' 16-bit log2 steps.
    let jump = EDGE_DEPTH_JUMP.ln_1p() / std::f64::consts::LN_2 * 65535.0 / (2.0 * DEPTH_LOG2_SPAN);
    let edge = EDGE_COLOR.map(super::to_byte);
    for r in 0..h {
        for c in 0..w {
            let (face, depth) = id(c, r);
            let differs = |(f, d): (u8, u32)| {
                f != face || (face != 0 && (d as f64 - depth as f64).abs() > jump)
            };
            let right = c + 1 < w && differs(id(c + 1, r));
            let below = r + 1 < h && differs(id(c, r + 1));
            if right || below {
                let i = 4 * (r * w + c);
                image.rgba[i..i + 3].copy_from_slice(&edge);
            }
        }
    }
}

/// A relative jump in distance between neighbouring pixels that draws an
/// edge line.
pub const EDGE_DEPTH_JUMP: f64 = 0.05;
