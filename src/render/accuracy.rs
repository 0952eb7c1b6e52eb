//! The accuracy harness: hit masks of the renderers against a dense,
//! brute-force reference (the CPU renderer in f64 running Newton on every
//! face from a fine grid of cells, no closed forms), from eight viewpoints
//! around each solid.

use super::camera::{View, DEFAULT_DISTANCE_FACTOR};
use super::cpu::{CpuRenderer, Search};
use super::gpu::GpuRenderer;
use super::{Image, Progress, RenderOptions, Renderer, ShadeMode};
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
    /// The exact method on the GPU.
    pub exact_gpu: Wrong,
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
    /// Pixels on the solid in both that show another face: the ray kept a
    /// farther root (on a silhouette, the face behind). A ray through an
    /// edge that two faces share may take either; such ties count too.
    pub face: usize,
}

impl Wrong {
    /// Compares two renders in face colours (`ShadeMode::Faces`).
    fn of(image: &Image, reference: &Image) -> Wrong {
        let background = RenderOptions::default()
            .style
            .background
            .map(super::to_byte);
        let mut wrong = Wrong::default();
        for (p, q) in image.rgba.chunks(4).zip(reference.rgba.chunks(4)) {
            let (p, q) = (&p[..3], &q[..3]);
            if (p == background) != (q == background) {
                wrong.mask += 1;
            } else if p
                .iter()
                .zip(q)
                .any(|(x, y)| x.abs_diff(*y) > FACE_COLOUR_SLACK)
            {
                wrong.face += 1;
            }
        }
        wrong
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
) -> Result<Accuracy, String> {
    let options = RenderOptions {
        shade: ShadeMode::Faces,
        ..RenderOptions::default()
    };
    let bounds = exact.solid.bounds();
    let cpu = CpuRenderer::new(&exact.solid);
    let exact_on_gpu = Renderer::on_gpu(gpu, exact).map_err(|e| e.to_string())?;
    let paper_on_gpu = Renderer::on_gpu(gpu, paper).map_err(|e| e.to_string())?;
    let reference = CpuRenderer::with_search(&exact.solid, Search::REFERENCE);
    let hidden = Progress::hidden();
    let mut result = Accuracy {
        pixels: 0,
        exact_gpu: Wrong::default(),
        exact_cpu: Wrong::default(),
        paper_gpu: Wrong::default(),
    };
    for view in views(&bounds) {
        let camera = view.camera(&exact.solid, width, height);
        let truth = reference.render(&camera, &options, &hidden);
        let gpu_exact = exact_on_gpu
            .render(&camera, &options, &hidden)
            .map_err(|e| e.to_string())?;
        let gpu_paper = paper_on_gpu
            .render(&camera, &options, &hidden)
            .map_err(|e| e.to_string())?;
        let cpu_exact = cpu.render(&camera, &options, &hidden);
        result.pixels += (width * height) as usize;
        for (total, image) in [
            (&mut result.exact_gpu, &gpu_exact),
            (&mut result.exact_cpu, &cpu_exact),
            (&mut result.paper_gpu, &gpu_paper),
        ] {
            let wrong = Wrong::of(image, &truth);
            total.mask += wrong.mask;
            total.face += wrong.face;
        }
    }
    Ok(result)
}
