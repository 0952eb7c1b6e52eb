//! The accuracy harness: hit masks of the renderers against a dense,
//! brute-force reference (the CPU renderer in f64 running Newton on every
//! face from a fine grid of cells, no closed forms), from eight viewpoints
//! around each solid.

use super::camera::View;
use super::cpu::{CpuRenderer, Search};
use super::gpu::GpuRenderer;
use super::{Image, Progress, RenderOptions, ShadeMode};
use crate::Compiled;

/// Eight views around the solid: every 45° of θ, alternately from above and
/// from below the equator.
pub fn views() -> [View; 8] {
    std::array::from_fn(|k| View {
        theta_deg: 45.0 * k as f64 + 10.0,
        phi_deg: if k % 2 == 0 { 60.0 } else { 110.0 },
        ..View::default()
    })
}

/// Wrong pixels per renderer for one solid, summed over the views.
#[derive(Clone, Debug, PartialEq)]
pub struct Accuracy {
    pub pixels: usize,
    pub exact_gpu: usize,
    pub exact_cpu: usize,
    pub paper_gpu: usize,
}

/// Which pixels show the solid.
fn mask(image: &Image) -> Vec<bool> {
    let bg = RenderOptions::default()
        .style
        .background
        .map(super::to_byte);
    image.rgba.chunks(4).map(|p| p[..3] != bg).collect()
}

fn wrong(a: &[bool], reference: &[bool]) -> usize {
    a.iter().zip(reference).filter(|(x, y)| x != y).count()
}

/// Renders `exact` and `paper` (one solid, both methods) from every view at
/// `width`×`height` and counts the pixels whose coverage differs from the
/// reference.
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
    let reference = CpuRenderer::with_search(&exact.solid, Search::REFERENCE);
    let hidden = Progress::hidden();
    let mut result = Accuracy {
        pixels: 0,
        exact_gpu: 0,
        exact_cpu: 0,
        paper_gpu: 0,
    };
    for view in views() {
        let camera = view.camera(&bounds, width, height);
        let truth = mask(&reference.render(&camera, &options, &hidden));
        let gpu_exact = gpu
            .render(exact, &camera, &options, &hidden)
            .map_err(|e| e.to_string())?;
        let gpu_paper = gpu
            .render(paper, &camera, &options, &hidden)
            .map_err(|e| e.to_string())?;
        result.pixels += truth.len();
        result.exact_gpu += wrong(&mask(&gpu_exact), &truth);
        result.exact_cpu += wrong(&mask(&cpu.render(&camera, &options, &hidden)), &truth);
        result.paper_gpu += wrong(&mask(&gpu_paper), &truth);
    }
    Ok(result)
}
