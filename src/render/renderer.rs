//! One entry to rendering a compiled solid: the GPU with the solid's
//! pipeline, built once, or the CPU renderer, when asked or when there is
//! no GPU. `tpps render`, turntables, the accuracy harness and the
//! benchmarks draw through it.

use super::camera::{Camera, View};
use super::cpu::CpuRenderer;
use super::gpu::{GpuError, GpuRenderer, SolidPipeline, FORMAT};
use super::{Image, Progress, RenderOptions};
use crate::{Compiled, Method};

/// Which renderer draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The GPU, or the CPU where no GPU adapter is found.
    #[default]
    Auto,
    /// The GPU only: no adapter is an error.
    Gpu,
    /// The CPU renderer, without trying the GPU.
    Cpu,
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
    /// A section plane was asked of a solid compiled without sections.
    #[error("a section needs a solid compiled with sections (tpps::compile_variant)")]
    NotSectioned,
}

/// A compiled solid made ready to draw, as often as wanted.
pub struct Renderer {
    drawer: Drawer,
    section: bool,
    /// Why the GPU was passed over for the CPU, under `Backend::Auto`.
    fallback: Option<String>,
}

enum Drawer {
    Gpu(Box<(GpuRenderer, SolidPipeline)>),
    Cpu(Box<CpuRenderer>),
}

impl Renderer {
    /// Prepares `compiled` for `backend`: the GPU's pipeline or the CPU's
    /// tables, built here once.
    pub fn new(compiled: &Compiled, backend: Backend) -> Result<Renderer, RenderError> {
        let mut fallback = None;
        if backend != Backend::Cpu {
            match GpuRenderer::new() {
                Ok(gpu) => return Renderer::on_gpu(&gpu, compiled),
                Err(GpuError::NoAdapter(why)) if backend == Backend::Auto => fallback = Some(why),
                Err(e) => return Err(e.into()),
            }
        }
        if compiled.method == Method::Paper {
            return Err(RenderError::PaperOnCpu);
        }
        Ok(Renderer {
            drawer: Drawer::Cpu(Box::new(CpuRenderer::new(&compiled.solid))),
            section: compiled.section,
            fallback,
        })
    }

    /// Prepares `compiled` on a GPU already open (shared: wgpu's handles
    /// are reference-counted).
    pub fn on_gpu(gpu: &GpuRenderer, compiled: &Compiled) -> Result<Renderer, RenderError> {
        let pipeline = gpu.pipeline(compiled.naga_module(), FORMAT)?;
        Ok(Renderer {
            drawer: Drawer::Gpu(Box::new((gpu.clone(), pipeline))),
            section: compiled.section,
            fallback: None,
        })
    }

    /// Why the CPU draws though the GPU was asked for first (no adapter).
    pub fn fallback(&self) -> Option<&str> {
        self.fallback.as_deref()
    }

    /// Whether the GPU draws.
    pub fn is_gpu(&self) -> bool {
        matches!(self.drawer, Drawer::Gpu(_))
    }

    /// Renders one image.
    pub fn render(
        &self,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, RenderError> {
        if options.section.is_some() && !self.section {
            return Err(RenderError::NotSectioned);
        }
        match &self.drawer {
            Drawer::Gpu(gpu) => Ok(gpu.0.render_with(&gpu.1, camera, options, progress)?),
            Drawer::Cpu(cpu) => Ok(cpu.render(camera, options, progress)),
        }
    }
}

/// The views of a turntable: `frames` eyes a full turn around the vertical
/// axis through the target, starting at `view`.
pub fn turntable(view: &View, frames: u32) -> impl Iterator<Item = View> + '_ {
    (0..frames).map(move |k| View {
        theta_deg: view.theta_deg + 360.0 * k as f64 / frames as f64,
        ..*view
    })
}
