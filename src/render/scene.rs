//! The solids of a scene drawn together: each by its own [`Renderer`] (the
//! GPU's pipeline or the CPU's tables), into a colour and a depth image of
//! the same camera, kept pixel by pixel where its depth is the nearest. The
//! depth is the distance along the pixel's ray, exact on either backend, so
//! one solid hides another as it would in one picture.

use super::renderer::{Backend, Fallback, Pipeline, RenderError, Renderer};
use super::{Camera, DepthImage, Image, Progress, RenderOptions, ShadeMode};
use crate::Compiled;

/// A solid of a scene made ready to draw, with its colour.
struct SceneSolid {
    renderer: Renderer,
    color: Option<[f64; 3]>,
}

/// The solids of a scene made ready to draw, as often as wanted.
pub struct SceneRenderer {
    solids: Vec<SceneSolid>,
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

impl SceneRenderer {
    /// Prepares each solid (compiled, with its colour where the scene gives
    /// one) for `backend`: one GPU device for all, or the CPU.
    pub fn new(
        solids: &[(Compiled, Option<[f64; 3]>)],
        backend: Backend,
        pipeline: Pipeline,
    ) -> Result<SceneRenderer, RenderError> {
        let mut prepared: Vec<SceneSolid> = Vec::with_capacity(solids.len());
        for (compiled, color) in solids {
            let renderer = match prepared.first().and_then(|s| s.renderer.gpu()) {
                Some(gpu) => Renderer::on_gpu_with(gpu, compiled, pipeline)?,
                None => match prepared.first() {
                    // The first decided between the GPU and the CPU.
                    Some(_) => Renderer::new_with(compiled, Backend::Cpu, pipeline)?,
                    None => Renderer::new_with(compiled, backend, pipeline)?,
                },
            };
            prepared.push(SceneSolid {
                renderer,
                color: *color,
            });
        }
        Ok(SceneRenderer { solids: prepared })
    }

    /// What draws, in words ([`Renderer::device`]).
    pub fn device(&self) -> String {
        self.solids[0].renderer.device()
    }

    /// Why the CPU draws under `Backend::Auto`.
    pub fn fallback(&self) -> Option<&Fallback> {
        self.solids[0].renderer.fallback()
    }

    /// The options a solid is drawn with: its colour (the scene's, else
    /// `options`'), and in `ShadeMode::Faces` the k-th of [`solid_color`]
    /// lit, so that the solids tell apart.
    fn options_of(&self, k: usize, options: &RenderOptions) -> RenderOptions {
        let mut own = *options;
        if options.shade == ShadeMode::Faces {
            own.shade = ShadeMode::Lambert;
            own.style.color = solid_color(k);
        } else if let Some(color) = self.solids[k].color {
            own.style.color = color;
        }
        own
    }

    /// Renders the scene as `camera` sees it; `progress` counts solids. A
    /// heat map without a scale gets the most steps of any solid's pixel.
    /// Supersampling draws every solid at that many times the size, one
    /// sample a pixel, and averages the composite: averaged in each solid's
    /// own picture, a silhouette's pixel would blend with the background
    /// where another solid stands behind it.
    pub fn render(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError> {
        let mut options = *options;
        if options.shade == ShadeMode::Iterations && options.heat_scale.is_none() {
            options.heat_scale = Some(self.heat_scale(camera, &options)?);
        }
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

    /// Every solid drawn as `options` say (one sample a pixel), each pixel
    /// the nearest solid's.
    fn composite(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError> {
        let mut nearest: Option<(Image, DepthImage)> = None;
        for (k, solid) in self.solids.iter().enumerate() {
            let own = self.options_of(k, options);
            let hidden = Progress::hidden();
            let image = solid.renderer.render(camera, &own, &hidden)?;
            let depth = solid.renderer.depth(camera, &own)?;
            nearest = Some(match nearest {
                None => (image, depth),
                Some((mut kept, mut kept_depth)) => {
                    keep_nearer(&mut kept, &mut kept_depth, &image, &depth);
                    (kept, kept_depth)
                }
            });
            progress.advance(1);
        }
        Ok(nearest.expect("a scene has a solid").0)
    }

    /// The most Newton steps any pixel of any solid takes in this picture
    /// (at least one): a heat map's scale ([`Renderer::heat_scale`]).
    pub fn heat_scale(&self, camera: &Camera, options: &RenderOptions) -> Result<u32, RenderError> {
        let mut scale = 1;
        for solid in &self.solids {
            scale = scale.max(solid.renderer.heat_scale(camera, options)?);
        }
        Ok(scale)
    }

    /// The distance along each pixel's ray to the nearest solid (+inf on a
    /// miss).
    pub fn depth(
        &self,
        camera: &Camera,
        options: &RenderOptions,
    ) -> Result<DepthImage, RenderError> {
        let mut nearest: Option<DepthImage> = None;
        for solid in &self.solids {
            let depth = solid.renderer.depth(camera, options)?;
            nearest = Some(match nearest {
                None => depth,
                Some(mut kept) => {
                    for (a, b) in kept.depth.iter_mut().zip(&depth.depth) {
                        *a = a.min(*b);
                    }
                    kept
                }
            });
        }
        Ok(nearest.expect("a scene has a solid"))
    }
}

/// Where `depth` is nearer than `kept_depth`, the pixel of `image` replaces
/// `kept`'s (ties keep the earlier solid).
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
