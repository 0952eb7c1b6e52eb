//! The proxy pass's pipelines: one a kind of proxy and a surface, made
//! for a shading mode when a frame first asks for it (on a thread for an
//! interactive frame), and the runs of draws they are used for.

use super::{proxy_shader, DEPTH, MARKS};
use crate::look::ShadeMode;
use crate::render::gpu::GpuError;
use crate::Compiled;
use std::sync::{Arc, Condvar, Mutex};

/// The proxy pass's pipelines of each draw of each of `kinds`, drawing
/// into `format`, their stages from `shader` of the draw's surface (made
/// once a surface).
pub(super) fn pass_pipelines(
    device: &wgpu::Device,
    (layout, format): (&wgpu::PipelineLayout, wgpu::TextureFormat),
    mut shader: impl FnMut(Option<u32>) -> Result<wgpu::ShaderModule, GpuError>,
    kinds: &[Kind],
) -> Result<Pass, GpuError> {
    let mut modules: Vec<(Option<u32>, wgpu::ShaderModule)> = Vec::new();
    let mut pass = Vec::with_capacity(kinds.len());
    for kind in kinds {
        let mut pipelines = Vec::with_capacity(kind.draws.len());
        for (surface, _) in &kind.draws {
            let module = match modules.iter().find(|(s, _)| s == surface) {
                Some((_, module)) => module.clone(),
                None => {
                    let module = shader(*surface)?;
                    modules.push((*surface, module.clone()));
                    module
                }
            };
            let module = &module;
            pipelines.push(
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(kind.entries.1),
                    layout: Some(layout),
                    vertex: wgpu::VertexState {
                        module,
                        entry_point: Some(kind.entries.0),
                        compilation_options: Default::default(),
                        buffers: &[Some(wgpu::VertexBufferLayout {
                            array_stride: kind.stride as u64,
                            step_mode: kind.step_mode,
                            attributes: kind.attributes,
                        })],
                    },
                    primitive: wgpu::PrimitiveState {
                        cull_mode: kind.cull_mode,
                        ..Default::default()
                    },
                    depth_stencil: Some(wgpu::DepthStencilState {
                        format: DEPTH,
                        depth_write_enabled: Some(true),
                        depth_compare: Some(wgpu::CompareFunction::Greater),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some(kind.entries.1),
                        compilation_options: Default::default(),
                        targets: &[Some(format.into()), Some(MARKS.into())],
                    }),
                    multiview_mask: None,
                    cache: None,
                }),
            );
        }
        pass.push(pipelines);
    }
    Ok(pass)
}

/// The runs of equal surfaces in `surfaces` (of consecutive vertices or
/// instances), each its surface and its range.
pub(super) fn runs(surfaces: impl Iterator<Item = u32>) -> Draws {
    let mut out: Draws = Vec::new();
    for (k, surface) in (0..).zip(surfaces) {
        match out.last_mut() {
            Some((Some(last), range)) if *last == surface => range.end = k + 1,
            _ => out.push((Some(surface), k..k + 1)),
        }
    }
    out
}

/// One kind of proxy there is: its stages, its vertices (or instances) and
/// their layout, which faces it culls, and its draws: each a range of the
/// vertices (or instances) whose fragments solve one surface, where that
/// surface is given (a software rasteriser runs every surface's branch of
/// a fragment that could solve any).
#[derive(Clone)]
pub(super) struct Kind {
    pub(super) entries: (&'static str, &'static str),
    pub(super) attributes: &'static [wgpu::VertexAttribute],
    pub(super) stride: usize,
    pub(super) step_mode: wgpu::VertexStepMode,
    pub(super) cull_mode: Option<wgpu::Face>,
    pub(super) buffer: wgpu::Buffer,
    pub(super) draws: Draws,
}

/// A kind's draws: each a surface (where one is given) and a range of
/// vertices or instances.
pub(super) type Draws = Vec<(Option<u32>, std::ops::Range<u32>)>;

impl Kind {
    /// The kind with stages `entries`, vertex layout `attributes` and
    /// culling `cull_mode`, its vertices (or instances, by `step_mode`)
    /// `items` drawn in `draws`; None where there are none.
    pub(super) fn new<T: bytemuck::Pod>(
        device: &wgpu::Device,
        (entries, attributes, cull_mode): (
            (&'static str, &'static str),
            &'static [wgpu::VertexAttribute],
            Option<wgpu::Face>,
        ),
        items: &[T],
        (step_mode, draws): (wgpu::VertexStepMode, Draws),
    ) -> Option<Kind> {
        use wgpu::util::DeviceExt;
        (!items.is_empty()).then(|| Kind {
            entries,
            attributes,
            stride: std::mem::size_of::<T>(),
            step_mode,
            cull_mode,
            buffer: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("tpps proxies"),
                contents: bytemuck::cast_slice(items),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            draws,
        })
    }
}

/// The proxy pass's pipelines of one shading mode, one a draw of each
/// kind.
pub(super) type Pass = Vec<Vec<wgpu::RenderPipeline>>;

/// Where the proxy pass of one shading mode stands.
pub(super) enum PassState {
    /// No frame has asked for it.
    Absent,
    /// A thread is making it.
    Making,
    Made(Pass),
    /// Its pipelines could not be made: the search draws that mode.
    Failed,
}

/// The proxy passes of every shading mode, shared with the threads that
/// make them.
pub(super) struct Passes {
    pub(super) states: Mutex<[PassState; ShadeMode::ALL.len()]>,
    /// Notified when a thread has settled a pass (made or failed).
    pub(super) settled: Condvar,
}

impl Passes {
    pub(super) fn states(&self) -> std::sync::MutexGuard<'_, [PassState; ShadeMode::ALL.len()]> {
        self.states.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Whether a frame whose shading mode's proxy pass is not made yet waits
/// for it ([`super::ProxyPipeline::set_view`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Making {
    /// It waits while the pass is made: a still, one frame.
    Wait,
    /// It is drawn by the whole search (the same picture) while a thread
    /// makes the pass: an interactive frame, which should not stall while
    /// a mode's shaders compile (up to a second a mode on a software
    /// rasteriser).
    Meanwhile,
}

/// What making a mode's proxy pass takes, apart from the pipeline.
#[derive(Clone)]
pub(super) struct PassMaker {
    pub(super) device: wgpu::Device,
    pub(super) layout: wgpu::PipelineLayout,
    pub(super) format: wgpu::TextureFormat,
    pub(super) compiled: Arc<Compiled>,
    pub(super) kinds: Vec<Kind>,
}

impl PassMaker {
    /// The proxy pass of `shade`; None where its pipelines cannot be made,
    /// or where `wanted` turns false before they are.
    pub(super) fn make(&self, shade: ShadeMode, wanted: &dyn Fn() -> bool) -> Option<Pass> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let made = pass_pipelines(
            &self.device,
            (&self.layout, self.format),
            |surface| match wanted() {
                true => proxy_shader(&self.device, &self.compiled, (shade, surface)),
                false => Err(GpuError::Abandoned),
            },
            &self.kinds,
        );
        let failed = pollster::block_on(scope.pop()).is_some();
        made.ok().filter(|_| !failed)
    }
}
