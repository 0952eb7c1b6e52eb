//! Shading, as `shade` in `shaders/raycast.wgsl` does it, for the CPU renderer.

use super::camera::Frame;
use crate::intersect::{dot, V3};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShadeMode {
    #[default]
    Lambert = 0,
    /// The normal's components mapped to RGB.
    Normals = 1,
    /// Newton steps per pixel as a heat map.
    Iterations = 2,
    /// A colour per boundary face hit.
    Faces = 3,
    /// For benchmarks: Newton steps in red and green (low, high byte), face
    /// solves in blue, exactly.
    Counts = 4,
}

/// Colours and light, all in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    pub color: V3,
    pub background: V3,
    pub ambient: f64,
}

impl Default for Style {
    /// The paper's copper (205, 127, 50) on grey (204, 204, 204), ambient 0.1.
    fn default() -> Style {
        Style {
            color: [205.0 / 255.0, 127.0 / 255.0, 50.0 / 255.0],
            background: [0.8, 0.8, 0.8],
            ambient: 0.1,
        }
    }
}

pub const GAMMA: f64 = 0.45;
/// Iteration counts at or above this are the hottest colour of the heat map.
pub const HEAT_MAX: f64 = 200.0;

/// The colour of each face in `ShadeMode::Faces`, in the paper's order.
pub const FACE_COLORS: [V3; 6] = [
    [0.90, 0.30, 0.25],
    [0.95, 0.65, 0.20],
    [0.30, 0.70, 0.35],
    [0.25, 0.65, 0.85],
    [0.45, 0.35, 0.85],
    [0.85, 0.40, 0.75],
];

/// The face index of a section's cut face.
pub const SECTION_FACE: usize = 6;

/// What a ray found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f64,
    /// The face index in the paper's order, `SECTION_FACE` on a section's
    /// cut face, or None on a miss.
    pub face: Option<usize>,
    pub normal: V3,
    /// On the cut face: u, v, w scaled to [0, 1].
    pub params: V3,
    /// Newton steps (a closed-form solve counts one) of the `solves` face
    /// systems tried.
    pub iterations: u32,
    pub solves: u32,
}

impl Hit {
    pub const MISS: Hit = Hit {
        t: 1e30,
        face: None,
        normal: [0.0; 3],
        params: [0.0; 3],
        iterations: 0,
        solves: 0,
    };
}

pub fn shade(hit: &Hit, frame: &Frame, mode: ShadeMode, style: &Style) -> V3 {
    if mode == ShadeMode::Iterations {
        let s = (hit.iterations as f64 / HEAT_MAX).clamp(0.0, 1.0);
        return [3.0 * s, 3.0 * s - 1.0, 3.0 * s - 2.0].map(|c| c.clamp(0.0, 1.0));
    }
    if mode == ShadeMode::Counts {
        let steps = hit.iterations.min(65535);
        return [steps & 255, steps >> 8, hit.solves.min(255)].map(|c| c as f64 / 255.0);
    }
    let Some(face) = hit.face else {
        return style.background;
    };
    // The cut face shows the parameters of its points, unlit.
    if face == SECTION_FACE && mode != ShadeMode::Normals {
        return hit.params;
    }
    match mode {
        ShadeMode::Normals => hit.normal.map(|c| c * 0.5 + 0.5),
        ShadeMode::Faces => FACE_COLORS[face],
        _ => {
            let intensity =
                style.ambient + (1.0 - style.ambient) * dot(hit.normal, frame.light).max(0.0);
            style.color.map(|c| c * intensity.powf(GAMMA))
        }
    }
}
