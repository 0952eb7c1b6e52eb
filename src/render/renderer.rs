//! One entry to rendering a compiled solid: the GPU with the solid's
//! pipeline, built once, or the CPU renderer, when asked or when there is
//! no GPU. `tpps render`, turntables, the accuracy harness and the
//! benchmarks draw through it.

use super::camera::{Camera, View};
use super::cpu::CpuRenderer;
use super::gpu::{GpuError, GpuRenderer, SolidPipeline, FORMAT};
use super::proxy::{Making, ProxyPipeline, ProxyTargets};
use super::{DepthImage, Image, Progress, RenderOptions, ShadeMode};
use crate::solid::Solid;
use crate::{Compiled, Method};

/// Which renderer draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The GPU where it is hardware, the CPU renderer where the only
    /// adapter is a software rasteriser (it draws the exact method faster
    /// than one, without compiling a pipeline) or there is none.
    #[default]
    Auto,
    /// The GPU only: no adapter is an error.
    Gpu,
    /// The CPU renderer, without trying the GPU.
    Cpu,
}

/// How the GPU draws the exact method (the paper's is always full-screen).
/// The proxies' extra shaders take longer to compile than they save on one
/// picture (0.1–1.1 s more to the first picture on lavapipe): tpps's
/// commands draw a still by the full-screen search ([`Pipeline::STILL`]),
/// frames one after another by the proxies (the default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Pipeline {
    /// Boxes around the parts of the boundary, rasterised, tell each pixel
    /// which part to search (`render::proxy`): the cost follows the pixels
    /// the solid covers.
    #[default]
    Proxies,
    /// Every pixel runs the whole search: the form of the exported shaders
    /// (ShaderToy's too), kept for comparison.
    Fullscreen,
}

impl Pipeline {
    /// What shows one picture soonest: a still's pipeline, and the
    /// viewer's until its proxies are built.
    pub const STILL: Pipeline = Pipeline::Fullscreen;
}

/// Why a solid cannot be rendered as asked.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// The GPU could not be opened or could not draw.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The paper's method was asked of the CPU, which runs the exact method
    /// only.
    #[error("the CPU renderer runs the exact method only; the paper's method needs a GPU")]
    PaperOnCpu,
    /// A scene supersampled draws each solid at the samples times the
    /// size: past what tpps renders.
    #[error("a scene supersampled draws each solid at {width}×{height} ({samples} samples a side), more than {max}×{max}: use fewer --samples or a smaller image")]
    SupersampledTooLarge {
        /// The size drawn.
        width: u64,
        /// The size drawn.
        height: u64,
        /// Samples a side.
        samples: u32,
        /// The largest side.
        max: u32,
    },
    /// A picture with no pixels, or more a side than tpps renders.
    #[error("a picture of {width}×{height} pixels: tpps renders 1 to {max} a side")]
    Size {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
        /// The largest side.
        max: u32,
    },
    /// A section plane was asked of a solid compiled without sections.
    #[error("a section needs a solid compiled with sections (tpps::compile_variant)")]
    NotSectioned,
}

/// A compiled solid made ready to draw, as often as wanted.
pub struct Renderer {
    drawer: Drawer,
    section: bool,
    /// Why the GPU was passed over for the CPU, under `Backend::Auto`.
    fallback: Option<Fallback>,
}

/// Why `Backend::Auto` drew on the CPU.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// No GPU adapter was found (what wgpu said).
    NoAdapter(String),
    /// The only adapter rasterises in software (its name).
    Software(String),
}

impl std::fmt::Display for Fallback {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Fallback::NoAdapter(why) => write!(f, "no GPU adapter ({why})"),
            Fallback::Software(name) => {
                write!(
                    f,
                    "the GPU `{name}` is a software one, which the CPU outpaces on most solids"
                )
            }
        }
    }
}

enum Drawer {
    Gpu(Box<(GpuRenderer, GpuPipeline)>),
    Cpu(Box<CpuRenderer>),
}

/// A compiled solid made ready to draw on the GPU through one pipeline.
pub enum GpuPipeline {
    /// The full-screen search.
    Fullscreen(SolidPipeline),
    /// The proxies.
    Proxies(Box<ProxyPipeline>),
}

impl GpuPipeline {
    /// Prepares `compiled` to draw into `format` through `pipeline` (the
    /// paper's method always full-screen).
    pub fn new(
        gpu: &GpuRenderer,
        compiled: &Compiled,
        pipeline: Pipeline,
        format: wgpu::TextureFormat,
    ) -> Result<GpuPipeline, GpuError> {
        Ok(match (compiled.method, pipeline) {
            (Method::Exact, Pipeline::Proxies) => {
                GpuPipeline::Proxies(Box::new(ProxyPipeline::new(gpu, compiled, format)?))
            }
            _ => GpuPipeline::Fullscreen(gpu.pipeline(
                compiled.naga_module(),
                compiled.tree(),
                format,
            )?),
        })
    }

    /// Records one frame of `camera`'s whole image into `view`; the proxy
    /// passes' textures are kept in `targets` (made again when the size
    /// changes). An interactive frame: where the proxy pass of its shading
    /// mode is not made yet, the whole search draws it while a thread makes
    /// the pass (`Making::Meanwhile`).
    pub fn draw(
        &self,
        gpu: &GpuRenderer,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        (camera, options): (&Camera, &RenderOptions),
        targets: &mut Option<ProxyTargets>,
    ) {
        let (width, height) = (camera.width, camera.height);
        match self {
            GpuPipeline::Fullscreen(p) => {
                gpu.set_view(p, camera, options);
                gpu.draw(encoder, p, view, width, 0..height, true, None);
            }
            GpuPipeline::Proxies(p) => {
                if targets.as_ref().is_none_or(|t| t.size() != (width, height)) {
                    *targets = Some(p.targets(gpu, (width, height)));
                }
                let targets = targets.as_ref().expect("made above");
                let route = p.set_view(gpu, camera, options, Making::Meanwhile);
                p.draw(encoder, targets, view, (camera, options), route);
            }
        }
    }
}

/// A GPU in words: its adapter's name and API.
pub(crate) fn gpu_words(gpu: &GpuRenderer) -> String {
    let info = gpu.adapter.get_info();
    format!("the GPU ({}, {:?})", info.name, info.backend)
}

/// Where a solid (or a scene) draws.
pub(crate) enum Device {
    /// On this GPU.
    Gpu(GpuRenderer),
    /// On the CPU, where `Backend::Auto` chose it for this reason.
    Cpu(Option<Fallback>),
}

impl Device {
    /// Where `backend` draws a solid compiled for `method`: `Auto` takes
    /// the CPU where the only adapter is a software one (faster there for
    /// the exact method) or there is none.
    pub(crate) fn choose(backend: Backend, method: Method) -> Result<Device, RenderError> {
        let mut fallback = None;
        if backend != Backend::Cpu {
            match GpuRenderer::new() {
                Ok(gpu)
                    if backend == Backend::Auto && gpu.is_software() && method == Method::Exact =>
                {
                    fallback = Some(Fallback::Software(gpu.adapter.get_info().name));
                }
                Ok(gpu) => return Ok(Device::Gpu(gpu)),
                Err(GpuError::NoAdapter(why)) if backend == Backend::Auto => {
                    fallback = Some(Fallback::NoAdapter(why))
                }
                Err(e) => return Err(e.into()),
            }
        }
        if method == Method::Paper {
            return Err(RenderError::PaperOnCpu);
        }
        Ok(Device::Cpu(fallback))
    }
}

impl Renderer {
    /// Prepares `compiled` for `backend`: the GPU's pipeline or the CPU's
    /// tables, built here once.
    pub fn new(compiled: &Compiled, backend: Backend) -> Result<Renderer, RenderError> {
        Renderer::new_with(compiled, backend, Pipeline::default())
    }

    /// [`Renderer::new`], with the GPU drawing through `pipeline`.
    pub fn new_with(
        compiled: &Compiled,
        backend: Backend,
        pipeline: Pipeline,
    ) -> Result<Renderer, RenderError> {
        let fallback = match Device::choose(backend, compiled.method)? {
            Device::Gpu(gpu) => return Renderer::on_gpu_with(&gpu, compiled, pipeline),
            Device::Cpu(fallback) => fallback,
        };
        Ok(Renderer {
            drawer: Drawer::Cpu(Box::new(CpuRenderer::with_plan(
                &compiled.solid,
                compiled.plan().clone(),
            ))),
            section: compiled.section,
            fallback,
        })
    }

    /// Prepares `compiled` on a GPU already open (shared: wgpu's handles
    /// are reference-counted).
    pub fn on_gpu(gpu: &GpuRenderer, compiled: &Compiled) -> Result<Renderer, RenderError> {
        Renderer::on_gpu_with(gpu, compiled, Pipeline::default())
    }

    /// [`Renderer::on_gpu`] through `pipeline` (the paper's method always
    /// full-screen).
    pub fn on_gpu_with(
        gpu: &GpuRenderer,
        compiled: &Compiled,
        pipeline: Pipeline,
    ) -> Result<Renderer, RenderError> {
        let pipeline = GpuPipeline::new(gpu, compiled, pipeline, FORMAT)?;
        Ok(Renderer {
            drawer: Drawer::Gpu(Box::new((gpu.clone(), pipeline))),
            section: compiled.section,
            fallback: None,
        })
    }

    /// Whether the GPU draws.
    pub fn is_gpu(&self) -> bool {
        self.gpu().is_some()
    }

    /// The GPU it draws on, where it does.
    pub fn gpu(&self) -> Option<&GpuRenderer> {
        match &self.drawer {
            Drawer::Gpu(gpu) => Some(&gpu.0),
            Drawer::Cpu(_) => None,
        }
    }

    fn draw(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError> {
        match &self.drawer {
            Drawer::Gpu(gpu) => Ok(match &gpu.1 {
                GpuPipeline::Fullscreen(p) => gpu.0.render_with(p, camera, options, progress)?,
                GpuPipeline::Proxies(p) => p.render(&gpu.0, camera, options, progress)?,
            }),
            Drawer::Cpu(cpu) => Ok(cpu.render(camera, options, progress)),
        }
    }
}

// The one-picture convenience of a GPU lives beside the renderer it
// makes, so that `gpu` needs nothing of this module.
impl GpuRenderer {
    /// Renders a compiled solid to an image, building its pipeline for
    /// this one image (a [`Renderer`] keeps it for many).
    pub fn render(
        &self,
        compiled: &Compiled,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError> {
        Renderer::on_gpu(self, compiled)?.render(camera, options, progress)
    }
}

/// What draws a model's pictures, on whichever device: a solid's
/// [`Renderer`] or a scene's [`super::scene::SceneRenderer`]. Commands draw
/// through it, so that a solid and a scene go one way.
pub trait Draw {
    /// One picture as `camera` sees it; `progress` counts its work. A heat
    /// map without a scale gets its own ([`with_heat_scale`]).
    fn render(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError>;
    /// The distance along each pixel's ray to the nearest boundary (+inf
    /// on a miss).
    fn depth(&self, camera: &Camera, options: &RenderOptions) -> Result<DepthImage, RenderError>;
    /// The most Newton steps any pixel of this picture takes (at least
    /// one).
    fn heat_scale(&self, camera: &Camera, options: &RenderOptions) -> Result<u32, RenderError>;
    /// What draws, in words.
    fn device(&self) -> String;
    /// Why the CPU draws under `Backend::Auto`, where it does.
    fn fallback(&self) -> Option<&Fallback>;
    /// What [`Draw::render`]'s progress counts for a picture of `camera`:
    /// its unit and how many.
    fn work(&self, camera: &Camera) -> (&'static str, u64);
}

impl Draw for Renderer {
    /// Why the CPU draws under `Backend::Auto`.
    fn fallback(&self) -> Option<&Fallback> {
        self.fallback.as_ref()
    }

    /// What draws, in words: the GPU adapter's name and API, or the CPU
    /// renderer and its threads.
    fn device(&self) -> String {
        match &self.drawer {
            Drawer::Gpu(gpu) => gpu_words(&gpu.0),
            Drawer::Cpu(_) => format!("the CPU ({} threads)", rayon::current_num_threads()),
        }
    }

    /// Renders one image. A heat map without a scale is first measured
    /// ([`Renderer::heat_scale`]).
    fn render(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError> {
        drawable(camera, options, self.section)?;
        if options.shade == ShadeMode::Iterations && options.heat_scale.is_none() {
            let scaled = with_heat_scale(self, &[*camera], options)?;
            return self.render(camera, &scaled, progress);
        }
        let mut image = self.draw(camera, options, progress)?;
        // Lines over the bytes of depths would be wrong depths.
        if options.edges && options.shade != ShadeMode::Depth {
            let ids = RenderOptions {
                shade: ShadeMode::Ids,
                samples: 1,
                ..*options
            };
            let ids = self.draw(camera, &ids, &Progress::hidden())?;
            super::shading::draw_edges(&mut image, &ids);
        }
        Ok(image)
    }

    /// The distance along each pixel's ray to the solid (+inf on a miss),
    /// cut by the section plane where `options` has one.
    fn depth(&self, camera: &Camera, options: &RenderOptions) -> Result<DepthImage, RenderError> {
        drawable(camera, options, self.section)?;
        let depth = options.data(ShadeMode::Depth);
        let image = self.draw(camera, &depth, &Progress::hidden())?;
        Ok(DepthImage::from_bytes(&image))
    }

    /// The most Newton steps any pixel of this picture takes (at least
    /// one): the heat map's own scale.
    fn heat_scale(&self, camera: &Camera, options: &RenderOptions) -> Result<u32, RenderError> {
        drawable(camera, options, self.section)?;
        let counts = options.data(ShadeMode::Counts);
        Ok(super::most_steps(&self.draw(
            camera,
            &counts,
            &Progress::hidden(),
        )?))
    }

    fn work(&self, camera: &Camera) -> (&'static str, u64) {
        ("rows", camera.height as u64)
    }
}

/// Refuses what no drawer draws: a section of a model compiled without
/// sections, or a picture of no pixels or of more than
/// [`super::MAX_IMAGE_SIDE`] a side.
pub(super) fn drawable(
    camera: &Camera,
    options: &RenderOptions,
    sectioned: bool,
) -> Result<(), RenderError> {
    if options.section.is_some() && !sectioned {
        return Err(RenderError::NotSectioned);
    }
    let max = super::MAX_IMAGE_SIDE;
    let side = 1..=max;
    if !side.contains(&camera.width) || !side.contains(&camera.height) {
        return Err(RenderError::Size {
            width: camera.width,
            height: camera.height,
            max,
        });
    }
    Ok(())
}

/// `options` with a heat map's scale decided where they give none: the
/// most Newton steps of any pixel in any of `cameras`' pictures (one
/// still, or every frame of a turntable, so that a colour means one count
/// throughout). Other shading modes come back as given.
pub fn with_heat_scale(
    draw: &dyn Draw,
    cameras: &[Camera],
    options: &RenderOptions,
) -> Result<RenderOptions, RenderError> {
    if options.shade != ShadeMode::Iterations || options.heat_scale.is_some() {
        return Ok(*options);
    }
    let mut scale = 1;
    for camera in cameras {
        scale = scale.max(draw.heat_scale(camera, options)?);
    }
    Ok(RenderOptions {
        heat_scale: Some(scale),
        ..*options
    })
}

/// The pictures of `cameras` (a turntable's frames) on one heat scale
/// ([`with_heat_scale`]); `progress` counts frames.
pub fn frames(
    draw: &dyn Draw,
    cameras: &[Camera],
    options: &RenderOptions,
    progress: &Progress,
) -> Result<Vec<Image>, RenderError> {
    let options = with_heat_scale(draw, cameras, options)?;
    cameras
        .iter()
        .map(|camera| {
            let frame = draw.render(camera, &options, &Progress::hidden());
            progress.advance(1);
            frame
        })
        .collect()
}

/// The views of a turntable of `solids` (one, or a scene's) in
/// `width`×`height` frames: `frames` eyes a full turn around the vertical
/// through the target, starting at `view`. The target (the solids' centre
/// where the view gives none) and the distance (where it gives none, the
/// least that frames every turn) stay fixed, so the solids turn in place.
pub fn turntable(
    view: &View,
    solids: &[&Solid],
    frames: u32,
    width: u32,
    height: u32,
) -> Vec<View> {
    let (samples, bounds) = super::camera::framing(solids);
    let first = view.with_azimuth(solids);
    let turned = |k: u32| View {
        theta_deg: first
            .theta_deg
            .map(|t| t + 360.0 * k as f64 / frames as f64),
        target: Some(view.target.unwrap_or(bounds.center)),
        ..first
    };
    let distance = view.distance.unwrap_or_else(|| {
        (0..frames)
            .map(|k| turned(k).fit(&samples, &bounds, width, height).1)
            .fold(0.0, f64::max)
    });
    (0..frames)
        .map(|k| View {
            distance: Some(distance),
            ..turned(k)
        })
        .collect()
}
