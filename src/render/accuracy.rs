//! The accuracy harness: hit masks of the renderers against a dense,
//! brute-force reference (the CPU renderer in f64 running Newton on every
//! face from a fine grid of cells, no closed forms), from eight viewpoints
//! around each solid.

use super::camera::{View, DEFAULT_DISTANCE_FACTOR};
use super::cpu::{CpuRenderer, Search};
use super::gpu::GpuRenderer;
use super::{
    DepthImage, Draw, Image, Pipeline, Progress, RenderError, RenderOptions, Renderer, ShadeMode,
};
use crate::geom::DVec3;
use crate::solid::Bounds;
use crate::Compiled;

/// Eight views around the solid in `bounds`: every 45° of θ about the
/// vertical, alternately from above and from below the equator, 2.5
/// bounding radii from its centre (an orbit of the bounding sphere, the
/// same for every renderer and method).
pub fn views(bounds: &Bounds) -> [View; 8] {
    std::array::from_fn(|k| View {
        theta_deg: Some(45.0 * k as f64 + 10.0),
        phi_deg: if k % 2 == 0 { 60.0 } else { 110.0 },
        target: Some(bounds.center),
        distance: Some(DEFAULT_DISTANCE_FACTOR * bounds.radius),
        ..View::default()
    })
}

/// Wrong pixels per renderer for one solid, summed over the views.
#[derive(Clone, Debug, PartialEq)]
pub struct Accuracy {
    /// The pixels each renderer drew, over all the views.
    pub pixels: usize,
    /// The exact method on the GPU, through the proxies (the default).
    pub exact_gpu: Wrong,
    /// The exact method on the GPU, full-screen.
    pub fullscreen_gpu: Wrong,
    /// The exact method on the CPU renderer.
    pub exact_cpu: Wrong,
    /// The paper's method on the GPU.
    pub paper_gpu: Wrong,
}

/// One renderer's wrong pixels against the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrong {
    /// Pixels whose hit mask (solid or background) differs.
    pub mask: usize,
    /// Pixels on the solid in both that show another face at another
    /// depth: the ray kept a farther root (on a silhouette, the face
    /// behind). A ray through an edge that two surfaces share may take
    /// either at the same point; such ties (depths within `TIE` of the
    /// bounding radius) do not count.
    pub face: usize,
    /// The largest angle, in degrees, between the renderer's normal and the
    /// reference's on the reference's interior pixels (those whose four
    /// neighbours show its face too) where both show the same face: so
    /// shading errors cannot hide behind a right mask. Normals are read from
    /// `ShadeMode::Normals` bytes, which resolve about half a degree.
    pub normal_deg: f64,
}

/// The normal a `ShadeMode::Normals` pixel shows.
fn decoded_normal(p: &[u8]) -> DVec3 {
    DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) / 255.0 * 2.0 - 1.0
}

/// Two hits on different surfaces are one point, a tie, where their depths
/// agree within this fraction of the bounding radius (the depth tolerance
/// of issue 34's acceptance; f32 rounding of a depth is about 1e-7 of it).
pub const TIE: f64 = 1e-4;

impl Wrong {
    /// Compares two renders in face colours (`ShadeMode::Faces`) with their
    /// depths, ties judged on `radius`.
    fn of(
        (image, depth): (&Image, &DepthImage),
        (reference, reference_depth): (&Image, &DepthImage),
        radius: f64,
    ) -> Wrong {
        let background = RenderOptions::default()
            .style
            .background
            .map(super::to_byte);
        let mut wrong = Wrong::default();
        let pixels = image.rgba.chunks(4).zip(reference.rgba.chunks(4));
        let depths = depth.depth.iter().zip(&reference_depth.depth);
        for ((p, q), (&d, &e)) in pixels.zip(depths) {
            let (p, q) = (&p[..3], &q[..3]);
            let tie = (f64::from(d) - f64::from(e)).abs() <= TIE * radius;
            if (p == background) != (q == background) {
                wrong.mask += 1;
            } else if !tie
                && p.iter()
                    .zip(q)
                    .any(|(x, y)| x.abs_diff(*y) > FACE_COLOUR_SLACK)
            {
                wrong.face += 1;
            }
        }
        wrong
    }

    /// Adds the normals' largest angle: `normals` and `reference_normals`
    /// in `ShadeMode::Normals`, `faces` and `reference` in faces.
    fn with_normals(
        mut self,
        (faces, normals): (&Image, &Image),
        (reference, reference_normals): (&Image, &Image),
    ) -> Wrong {
        let (w, h) = (reference.width, reference.height);
        let face = |image: &Image, c: u32, r: u32| image.pixel(c, r);
        for r in 1..h.saturating_sub(1) {
            for c in 1..w.saturating_sub(1) {
                let here = face(reference, c, r);
                let background = RenderOptions::default()
                    .style
                    .background
                    .map(super::to_byte);
                let interior = here[..3] != background
                    && [(c - 1, r), (c + 1, r), (c, r - 1), (c, r + 1)]
                        .iter()
                        .all(|&(x, y)| face(reference, x, y) == here);
                if !interior || face(faces, c, r) != here {
                    continue;
                }
                let seen = decoded_normal(&normals.pixel(c, r));
                let truth = decoded_normal(&reference_normals.pixel(c, r));
                let angle = seen.angle_between(truth).to_degrees();
                if angle.is_finite() {
                    self.normal_deg = self.normal_deg.max(angle);
                }
            }
        }
        self
    }
}

/// The face colours are far apart; a unorm target may round a channel of
/// the same colour one way or the other.
const FACE_COLOUR_SLACK: u8 = 8;

/// Renders `exact` and `paper` (one solid, both methods) from every view at
/// `width`×`height` and counts the pixels whose coverage, or face, differs
/// from the reference's.
pub fn measure(
    gpu: &GpuRenderer,
    exact: &Compiled,
    paper: &Compiled,
    width: u32,
    height: u32,
) -> Result<Accuracy, RenderError> {
    let options = RenderOptions {
        shade: ShadeMode::Faces,
        ..RenderOptions::default()
    };
    let normals = RenderOptions {
        shade: ShadeMode::Normals,
        ..RenderOptions::default()
    };
    let depths = RenderOptions {
        shade: ShadeMode::Depth,
        ..RenderOptions::default()
    };
    let bounds = exact.solid.bounds();
    let cpu = CpuRenderer::with_plan(&exact.solid, exact.plan().clone());
    let exact_on_gpu = Renderer::on_gpu(gpu, exact)?;
    let fullscreen_on_gpu = Renderer::on_gpu_with(gpu, exact, Pipeline::Fullscreen)?;
    let paper_on_gpu = Renderer::on_gpu(gpu, paper)?;
    let reference = CpuRenderer::with_search(&exact.solid, Search::REFERENCE);
    let hidden = Progress::hidden();
    let mut result = Accuracy {
        pixels: 0,
        exact_gpu: Wrong::default(),
        fullscreen_gpu: Wrong::default(),
        exact_cpu: Wrong::default(),
        paper_gpu: Wrong::default(),
    };
    for view in views(&bounds) {
        let camera = view.camera(&[&exact.solid], width, height);
        let on_cpu = |renderer: &CpuRenderer| {
            let draw = |o: &RenderOptions| renderer.render(&camera, o, &hidden);
            let depth = DepthImage::from_bytes(&draw(&depths));
            (draw(&options), draw(&normals), depth)
        };
        let truth = on_cpu(&reference);
        let on_gpu = |renderer: &Renderer| -> Result<(Image, Image, DepthImage), RenderError> {
            let draw = |o: &RenderOptions| renderer.render(&camera, o, &hidden);
            Ok((
                draw(&options)?,
                draw(&normals)?,
                renderer.depth(&camera, &options)?,
            ))
        };
        let gpu_exact = on_gpu(&exact_on_gpu)?;
        let gpu_fullscreen = on_gpu(&fullscreen_on_gpu)?;
        let gpu_paper = on_gpu(&paper_on_gpu)?;
        let cpu_exact = on_cpu(&cpu);
        result.pixels += (width * height) as usize;
        for (total, image) in [
            (&mut result.exact_gpu, &gpu_exact),
            (&mut result.fullscreen_gpu, &gpu_fullscreen),
            (&mut result.exact_cpu, &cpu_exact),
            (&mut result.paper_gpu, &gpu_paper),
        ] {
            let wrong = Wrong::of((&image.0, &image.2), (&truth.0, &truth.2), bounds.radius)
                .with_normals((&image.0, &image.1), (&truth.0, &truth.1));
            total.mask += wrong.mask;
            total.face += wrong.face;
            total.normal_deg = total.normal_deg.max(wrong.normal_deg);
        }
    }
    Ok(result)
}
