//! A scene drawn on the GPU in one pass: the scene's one module
//! ([`CompiledScene`], what `tpps compile` writes of it), a pipeline for
//! each distinct shape's `fs_embed` made once, drawn once per solid that
//! places it, into one
//! colour and one depth attachment. The depth test keeps the nearest solid
//! at each pixel; a scissor around each solid's bounds keeps the work to
//! the pixels it may cover, so a frame costs what its solids cover, not
//! the number of solids.

use super::super::camera::Camera;
use super::super::embed::{self, EmbeddedInstance, EmbeddedSolid, EmbeddedView};
use super::super::gpu::{GpuError, GpuRenderer, FORMAT};
use super::super::{Image, RenderOptions};
use crate::geom::{DMat4, DVec3};
use crate::{Compiled, CompiledScene, NamedSolid, Variant};
use glam::DAffine3;
use glam::DVec4;

/// The depth attachment's format.
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The nearest the near plane comes, as a fraction of the far plane's
/// distance, where the eye stands inside a solid's bounds. Depth in f32
/// then tells apart, near the far plane, distances about 2⁻²⁴·far/
/// `NEAREST_NEAR` (6e-4 of it) apart; with the eye outside every solid's
/// bounds the near plane is the nearest bound's, and the depth as fine as
/// f32 allows.
pub(crate) const NEAREST_NEAR: f64 = 1e-4;

/// One solid of the scene: a shape and where it stands.
struct Placed {
    shape: usize,
    placement: DAffine3,
    uniforms: EmbeddedInstance,
    /// The cube around the shape's bounding sphere, in its coordinates.
    cube: [DVec3; 2],
}

/// The shapes of a scene made ready to draw on one GPU.
pub(crate) struct GpuScene {
    pub(crate) gpu: GpuRenderer,
    shapes: Vec<EmbeddedSolid>,
    solids: Vec<Placed>,
}

impl GpuScene {
    /// [`GpuScene::new`] for `solids` (compiled, with their colours).
    pub(crate) fn of(
        gpu: &GpuRenderer,
        solids: &[(Compiled, Option<[f64; 3]>)],
        format: wgpu::TextureFormat,
    ) -> Result<GpuScene, GpuError> {
        let named: Vec<NamedSolid> = solids
            .iter()
            .enumerate()
            .map(|(k, (compiled, color))| NamedSolid {
                name: format!("solid {k}"),
                span: 0..0,
                color: *color,
                solid: compiled.solid.clone(),
            })
            .collect();
        let Some((first, _)) = solids.first() else {
            return Err(GpuError::Failed("a scene of no solids".to_string()));
        };
        let variant = Variant {
            method: first.method,
            section: solids.iter().all(|(c, _)| c.section),
        };
        let scene = CompiledScene::new(&named, Default::default(), variant).map_err(|d| {
            GpuError::Failed(
                d.0.iter()
                    .map(|d| d.message.as_str())
                    .collect::<Vec<_>>()
                    .join("; "),
            )
        })?;
        GpuScene::new(gpu.clone(), &scene, format)
    }

    /// Builds a pipeline for each shape of `scene` drawing into `format`,
    /// and uniforms for each solid.
    pub(crate) fn new(
        gpu: GpuRenderer,
        scene: &CompiledScene,
        format: wgpu::TextureFormat,
    ) -> Result<GpuScene, GpuError> {
        let module = gpu
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("tpps scene"),
                source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(
                    scene.naga_module().clone(),
                )),
            });
        let count: usize = scene.shapes.iter().map(|s| s.solids.len()).sum();
        let mut pipelines = Vec::with_capacity(scene.shapes.len());
        let mut placed: Vec<Option<Placed>> = (0..count).map(|_| None).collect();
        let trees = super::super::gpu::tree_buffer(&gpu.device, scene.tree());
        for (k, shape) in scene.shapes.iter().enumerate() {
            let pipeline = EmbeddedSolid::with_shader(
                &gpu.device,
                (&module, &trees),
                &shape.entry_point,
                format,
                DEPTH,
            )?;
            let sphere = shape.template.bounds().sphere();
            let reach = DVec3::splat(sphere.radius);
            for solid in &shape.solids {
                placed[solid.index] = Some(Placed {
                    shape: k,
                    placement: solid.placement,
                    uniforms: pipeline.instance(&gpu.device),
                    cube: [sphere.center - reach, sphere.center + reach],
                });
            }
            pipelines.push(pipeline);
        }
        Ok(GpuScene {
            gpu,
            shapes: pipelines,
            solids: placed
                .into_iter()
                .map(|p| p.expect("every solid is an instance of a shape"))
                .collect(),
        })
    }

    /// Draws every solid as `camera` sees it, the k-th with the options
    /// `options_of(k)` gives (one sample a pixel), onto `clear` (the
    /// colour of a miss), and reads the picture back (the scene made for
    /// [`FORMAT`]).
    pub(super) fn draw(
        &self,
        camera: &Camera,
        options_of: impl Fn(usize) -> RenderOptions,
        clear: wgpu::Color,
    ) -> Result<Image, GpuError> {
        let (width, height) = (camera.width, camera.height);
        let max = self.gpu.max_texture_size();
        if width > max || height > max {
            return Err(GpuError::TooLarge { width, height, max });
        }
        let device = &self.gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let color = embed::target(device, (width, height), FORMAT);
        let depth = self.depth_target((width, height));
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Failed(e.to_string()));
        }
        let mut encoder = device.create_command_encoder(&Default::default());
        let views = (
            color.create_view(&Default::default()),
            depth.create_view(&Default::default()),
        );
        self.record(
            &mut encoder,
            (&views.0, &views.1),
            camera,
            options_of,
            clear,
        );
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.read_image(&color)
    }

    /// A depth attachment for [`GpuScene::record`] of this size.
    pub(crate) fn depth_target(&self, (width, height): (u32, u32)) -> wgpu::Texture {
        let usage = wgpu::TextureUsages::empty();
        super::super::gpu::attachment(&self.gpu.device, (width, height), DEPTH, usage)
    }

    /// Writes every solid's uniforms and records the pass that draws them
    /// into `color` (of the format the scene was made for) and `depth` (of
    /// the same size, from [`GpuScene::depth_target`]), both cleared first.
    pub(crate) fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        (color, depth): (&wgpu::TextureView, &wgpu::TextureView),
        camera: &Camera,
        options_of: impl Fn(usize) -> RenderOptions,
        clear: wgpu::Color,
    ) {
        let (near, far) = self.depth_range(camera);
        let view = EmbeddedView::of(camera, near, far);
        let clip = view.projection * view.view;
        for (k, solid) in self.solids.iter().enumerate() {
            solid
                .uniforms
                .set_view(&self.gpu.queue, &view, &options_of(k), &solid.placement);
        }
        let mut pass = embed::scene_pass(encoder, color, depth, clear);
        for solid in &self.solids {
            let Some([x, y, w, h]) = solid.scissor(&clip, (camera.width, camera.height)) else {
                continue;
            };
            pass.set_scissor_rect(x, y, w, h);
            self.shapes[solid.shape].draw_instance(&mut pass, &solid.uniforms);
        }
    }

    /// The near and far planes' distances: around every solid's bounds,
    /// the near plane no nearer than `NEAREST_NEAR` of the far one.
    fn depth_range(&self, camera: &Camera) -> (f64, f64) {
        let forward = camera.frame().forward;
        let (mut nearest, mut farthest) = (f64::INFINITY, 0.0f64);
        for solid in &self.solids {
            for corner in solid.corners() {
                let along = (corner - camera.eye).dot(forward);
                nearest = nearest.min(along);
                farthest = farthest.max(along);
            }
        }
        let far = (farthest * 1.01).max(1e-6);
        (nearest.clamp(far * NEAREST_NEAR, far * 0.5) * 0.99, far)
    }
}

impl Placed {
    /// The corners of its bounding cube, in the world.
    fn corners(&self) -> impl Iterator<Item = DVec3> + '_ {
        let [lo, hi] = self.cube;
        (0..8).map(move |i| {
            let pick = |bit: u32, a: f64, b: f64| if i & bit == 0 { a } else { b };
            let corner = DVec3::new(
                pick(1, lo.x, hi.x),
                pick(2, lo.y, hi.y),
                pick(4, lo.z, hi.z),
            );
            self.placement.transform_point3(corner)
        })
    }

    /// The pixels (x, y, width, height) its bounds may cover in an image
    /// of `size` that `clip` projects onto; the whole image where a corner
    /// lies behind the eye, None where they cover none.
    fn scissor(&self, clip: &DMat4, (width, height): (u32, u32)) -> Option<[u32; 4]> {
        let (mut lo, mut hi) = (glam::DVec2::INFINITY, glam::DVec2::NEG_INFINITY);
        for corner in self.corners() {
            let c: DVec4 = *clip * corner.extend(1.0);
            if c.w <= 0.0 {
                return Some([0, 0, width, height]);
            }
            let at = glam::DVec2::new(
                (c.x / c.w + 1.0) * 0.5 * width as f64,
                (1.0 - c.y / c.w) * 0.5 * height as f64,
            );
            lo = lo.min(at);
            hi = hi.max(at);
        }
        // A pixel of margin for rounding.
        let x0 = (lo.x.floor() - 1.0).clamp(0.0, width as f64) as u32;
        let y0 = (lo.y.floor() - 1.0).clamp(0.0, height as f64) as u32;
        let x1 = (hi.x.ceil() + 1.0).clamp(0.0, width as f64) as u32;
        let y1 = (hi.y.ceil() + 1.0).clamp(0.0, height as f64) as u32;
        (x1 > x0 && y1 > y0).then_some([x0, y0, x1 - x0, y1 - y0])
    }
}
