//! The solids of a scene drawn together, one hiding another as it would
//! in one picture. On the GPU in one pass (`gpu`): each distinct shape
//! once, drawn at each place a solid puts it, the depth test keeping the
//! nearest. On the CPU each solid by its own [`Renderer`] into a colour and
//! a depth image of the same camera, kept pixel by pixel where its depth
//! (the distance along the pixel's ray, found in f64, kept as f32) is the
//! nearest: the oracle the GPU's placed shapes are tested against.

mod gpu;

pub(crate) use gpu::{GpuScene, NEAREST_NEAR};

use super::gpu::GpuRenderer;
use super::renderer::{Backend, Device, Draw, Fallback, Pipeline, RenderError, Renderer};
use super::{Camera, DepthImage, Image, Progress, RenderOptions, ShadeMode};
use crate::Compiled;

/// What draws the scene.
enum Drawer {
    /// The GPU, in one pass of placed shapes.
    Gpu(Box<gpu::GpuScene>),
    /// The CPU, a renderer per solid.
    Cpu(Vec<Renderer>),
}

/// The solids of a scene made ready to draw, as often as wanted.
pub struct SceneRenderer {
    drawer: Drawer,
    colors: Vec<Option<[f64; 3]>>,
    /// Whether every solid was compiled with sections.
    sectioned: bool,
    fallback: Option<Fallback>,
}

/// What `--shade faces` gives the k-th solid of a scene (lit, so that its
/// shape still shows): hues a golden angle apart, so that neighbours in the
/// file differ most.
pub fn solid_color(k: usize) -> [f64; 3] {
    let hue = (k as f64 * 0.618_033_988_75).fract() * 6.0;
    let x = 1.0 - (hue % 2.0 - 1.0).abs();
    let [r, g, b] = match hue as u32 {
        0 => [1.0, x, 0.0],
        1 => [x, 1.0, 0.0],
        2 => [0.0, 1.0, x],
        3 => [0.0, x, 1.0],
        4 => [x, 0.0, 1.0],
        _ => [1.0, 0.0, x],
    };
    // Pastel: a third of the way to white.
    [r, g, b].map(|c| 0.25 + 0.65 * c)
}

/// The options the k-th solid of a scene is drawn with: its colour (the
/// scene's, else `options`'), and in `ShadeMode::Faces` the k-th of
/// [`solid_color`] lit, so that the solids tell apart.
pub fn solid_options(k: usize, color: Option<[f64; 3]>, options: &RenderOptions) -> RenderOptions {
    let mut own = *options;
    if options.shade == ShadeMode::Faces {
        own.shade = ShadeMode::Lambert;
        own.style.color = solid_color(k);
    } else if let Some(color) = color {
        own.style.color = color;
    }
    own
}

impl SceneRenderer {
    /// Prepares the solids (compiled, with their colours where the scene
    /// gives them) for `backend`: on the GPU a pipeline for each distinct
    /// shape ([`crate::shapes::distinct`], each solid's pixels searched by
    /// `fs_embed` within its bounds), on the CPU tables for each solid.
    pub fn new(
        solids: &[(Compiled, Option<[f64; 3]>)],
        backend: Backend,
    ) -> Result<SceneRenderer, RenderError> {
        assert!(!solids.is_empty(), "a scene has a solid");
        let method = solids[0].0.method;
        let (drawer, fallback) = match Device::choose(backend, method)? {
            Device::Gpu(gpu) => return SceneRenderer::on_gpu(&gpu, solids),
            Device::Cpu(fallback) => {
                let renderers = solids
                    .iter()
                    .map(|(compiled, _)| {
                        Renderer::new_with(compiled, Backend::Cpu, Pipeline::default())
                    })
                    .collect::<Result<_, _>>()?;
                (Drawer::Cpu(renderers), fallback)
            }
        };
        Ok(SceneRenderer {
            drawer,
            colors: solids.iter().map(|(_, color)| *color).collect(),
            sectioned: solids.iter().all(|(c, _)| c.section),
            fallback,
        })
    }

    /// [`SceneRenderer::new`] on a GPU already open.
    pub fn on_gpu(
        gpu: &GpuRenderer,
        solids: &[(Compiled, Option<[f64; 3]>)],
    ) -> Result<SceneRenderer, RenderError> {
        let scene = GpuScene::of(gpu, solids, super::gpu::FORMAT)?;
        Ok(SceneRenderer {
            drawer: Drawer::Gpu(Box::new(scene)),
            colors: solids.iter().map(|(_, color)| *color).collect(),
            sectioned: solids.iter().all(|(c, _)| c.section),
            fallback: None,
        })
    }

    /// The options the k-th solid is drawn with ([`solid_options`]).
    fn options_of(&self, k: usize, options: &RenderOptions) -> RenderOptions {
        solid_options(k, self.colors[k], options)
    }

    /// Every solid drawn as `options` say (one sample a pixel), each pixel
    /// the nearest solid's.
    fn composite(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError> {
        let renderers = match &self.drawer {
            Drawer::Gpu(scene) => {
                let clear = super::proxy::miss_color(camera, options);
                let image = scene.draw(camera, |k| self.options_of(k, options), clear)?;
                progress.advance(self.colors.len() as u64);
                return Ok(image);
            }
            Drawer::Cpu(renderers) => renderers,
        };
        // A miss everywhere, as far as can be: a solid takes the pixels it
        // is nearer at (ties keep the earlier solid).
        let clear = super::proxy::miss_color(camera, options);
        let miss = [clear.r, clear.g, clear.b, clear.a].map(|c| (c * 255.0).round() as u8);
        let pixels = (camera.width * camera.height) as usize;
        let mut kept = Image {
            width: camera.width,
            height: camera.height,
            rgba: miss.repeat(pixels),
        };
        let mut kept_depth = DepthImage {
            width: camera.width,
            height: camera.height,
            depth: vec![f32::INFINITY; pixels],
        };
        for (k, renderer) in renderers.iter().enumerate() {
            let own = self.options_of(k, options);
            let hidden = Progress::hidden();
            let image = renderer.render(camera, &own, &hidden)?;
            let depth = renderer.depth(camera, &own)?;
            keep_nearer(&mut kept, &mut kept_depth, &image, &depth);
            progress.advance(1);
        }
        Ok(kept)
    }
}

impl Draw for SceneRenderer {
    /// What draws, in words ([`Draw::device`]).
    fn device(&self) -> String {
        match &self.drawer {
            Drawer::Gpu(scene) => super::renderer::gpu_words(&scene.gpu),
            Drawer::Cpu(renderers) => renderers[0].device(),
        }
    }

    /// Why the CPU draws under `Backend::Auto`.
    fn fallback(&self) -> Option<&Fallback> {
        self.fallback.as_ref()
    }

    /// Renders the scene as `camera` sees it; `progress` counts solids. A
    /// heat map without a scale gets the most steps of any pixel's solid.
    /// Supersampling draws every solid at that many times the size, one
    /// sample a pixel, and averages the composite: averaged in each solid's
    /// own picture, a silhouette's pixel would blend with the background
    /// where another solid stands behind it.
    fn render(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError> {
        super::renderer::drawable(camera, options, self.sectioned)?;
        let options = super::with_heat_scale(self, &[*camera], options)?;
        let one = RenderOptions {
            samples: 1,
            edges: false,
            ..options
        };
        let n = match options.shade {
            ShadeMode::Depth | ShadeMode::Ids | ShadeMode::Counts => 1,
            _ => options.samples.max(1),
        };
        let (width, height) = (
            camera.width as u64 * n as u64,
            camera.height as u64 * n as u64,
        );
        let max = super::MAX_IMAGE_SIDE;
        if width > max as u64 || height > max as u64 {
            return Err(RenderError::SupersampledTooLarge {
                width,
                height,
                samples: n,
                max,
            });
        }
        let fine = Camera {
            width: width as u32,
            height: height as u32,
            ..*camera
        };
        let mut image = shrink(self.composite(&fine, &one, progress)?, n);
        if options.edges && options.shade != ShadeMode::Depth {
            let ids = RenderOptions {
                shade: ShadeMode::Ids,
                ..one
            };
            let ids = self.composite(camera, &ids, &Progress::hidden())?;
            super::shading::draw_edges(&mut image, &ids);
        }
        Ok(image)
    }

    /// The most Newton steps a pixel of this picture takes for the solid
    /// it shows (at least one): a heat map's scale
    /// ([`Draw::heat_scale`]).
    fn heat_scale(&self, camera: &Camera, options: &RenderOptions) -> Result<u32, RenderError> {
        super::renderer::drawable(camera, options, self.sectioned)?;
        let counts = options.data(ShadeMode::Counts);
        Ok(super::most_steps(&self.composite(
            camera,
            &counts,
            &Progress::hidden(),
        )?))
    }

    /// The distance along each pixel's ray to the nearest solid (+inf on a
    /// miss).
    fn depth(&self, camera: &Camera, options: &RenderOptions) -> Result<DepthImage, RenderError> {
        super::renderer::drawable(camera, options, self.sectioned)?;
        let depth = options.data(ShadeMode::Depth);
        let image = self.composite(camera, &depth, &Progress::hidden())?;
        Ok(DepthImage::from_bytes(&image))
    }

    fn work(&self, _: &Camera) -> (&'static str, u64) {
        ("solids", self.colors.len() as u64)
    }
}

/// Where `depth` is nearer than `kept_depth`, the pixel of `image` replaces
/// `kept`'s (ties keep the earlier).
fn keep_nearer(kept: &mut Image, kept_depth: &mut DepthImage, image: &Image, depth: &DepthImage) {
    for (i, (d, k)) in depth
        .depth
        .iter()
        .zip(kept_depth.depth.iter_mut())
        .enumerate()
    {
        if d < k {
            *k = *d;
            kept.rgba[4 * i..4 * i + 4].copy_from_slice(&image.rgba[4 * i..4 * i + 4]);
        }
    }
}

/// `image` with each n×n block of pixels averaged into one.
fn shrink(image: Image, n: u32) -> Image {
    if n == 1 {
        return image;
    }
    let (width, height) = (image.width / n, image.height / n);
    let mut rgba = Vec::with_capacity((4 * width * height) as usize);
    for r in 0..height {
        for c in 0..width {
            let mut sum = [0u32; 4];
            for dy in 0..n {
                for dx in 0..n {
                    let p = image.pixel(c * n + dx, r * n + dy);
                    for (s, b) in sum.iter_mut().zip(p) {
                        *s += b as u32;
                    }
                }
            }
            let count = n * n;
            rgba.extend(sum.map(|s| ((s + count / 2) / count) as u8));
        }
    }
    Image {
        width,
        height,
        rgba,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solid_colors_differ_and_stay_in_range() {
        let colors: Vec<[f64; 3]> = (0..12).map(solid_color).collect();
        for (i, a) in colors.iter().enumerate() {
            assert!(a.iter().all(|c| (0.0..=1.0).contains(c)));
            for b in &colors[i + 1..] {
                let apart: f64 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
                assert!(apart > 0.05, "{a:?} {b:?}");
            }
        }
    }
}
