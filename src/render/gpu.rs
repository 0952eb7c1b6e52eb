//! The wgpu renderer: draws the compiled module's full-screen triangle into
//! an offscreen texture (headless) or a window's surface (the viewer).

use super::camera::{Camera, Frame};
use super::shading::HEAT_MAX;
use super::{Image, Progress, RenderOptions};
use crate::geom::DVec3;
use crate::shader::tree::TreeNode;
use std::borrow::Cow;
use wgpu::util::DeviceExt;

/// Why the GPU could not render.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GpuError {
    /// No adapter (no GPU and no software Vulkan): the caller may fall back
    /// to the CPU renderer.
    #[error("no GPU adapter found ({0})")]
    NoAdapter(String),
    /// An adapter was found but would not open a device.
    #[error("cannot open the GPU device: {0}")]
    Device(String),
    /// The image is larger than the device's largest texture.
    #[error("{width}×{height} is larger than this GPU's largest texture ({max}×{max})")]
    TooLarge {
        /// The image width asked for, in pixels.
        width: u32,
        /// The image height asked for, in pixels.
        height: u32,
        /// The device's largest 2D texture side, in pixels.
        max: u32,
    },
    /// The device reported an error (out of memory, lost, invalid use).
    #[error("the GPU failed: {0}")]
    Failed(String),
    /// A build on a thread stopped: what it was for is gone (a file
    /// reloaded, a window closed).
    #[error("stopped: no longer wanted")]
    Abandoned,
}

/// The offscreen format: unorm, since the shader applies gamma itself.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Rows drawn per submission: keeps each submission short (software
/// rasterisers and watchdogs) and lets a progress bar move.
pub(crate) const BAND_ROWS: u32 = 64;
/// The `Camera` uniform of `shaders/common.wgsl`, field for field (a test
/// holds its size and offsets to naga's layout of the parsed skeleton).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CameraUniform {
    /// xyz: the eye; w: the focal length.
    pub eye: [f32; 4],
    /// xyz: right; w: the image width in pixels.
    pub right: [f32; 4],
    /// xyz: up; w: the image height in pixels.
    pub up: [f32; 4],
    /// xyz: forward; w: the ambient light.
    pub forward: [f32; 4],
    /// rgb of the solid.
    pub color: [f32; 4],
    /// rgb of the background.
    pub background: [f32; 4],
    /// The section plane xyz · p = w, |xyz| = 1.
    pub section: [f32; 4],
    /// The shading mode, the samples per pixel side, 1 to cut by the
    /// section plane, and the Newton steps the heat map shows hottest.
    pub mode: [u32; 4],
    /// xyz: towards the key light (unit); w: unused.
    pub key_light: [f32; 4],
    /// xyz: towards the fill light (unit); w: unused.
    pub fill_light: [f32; 4],
}

impl CameraUniform {
    /// The byte offset of each field, in the order of
    /// `look::CAMERA_FIELDS`.
    pub const FIELD_OFFSETS: [usize; 10] = {
        use std::mem::offset_of;
        [
            offset_of!(CameraUniform, eye),
            offset_of!(CameraUniform, right),
            offset_of!(CameraUniform, up),
            offset_of!(CameraUniform, forward),
            offset_of!(CameraUniform, color),
            offset_of!(CameraUniform, background),
            offset_of!(CameraUniform, section),
            offset_of!(CameraUniform, mode),
            offset_of!(CameraUniform, key_light),
            offset_of!(CameraUniform, fill_light),
        ]
    };
}

/// The size of the `Camera` uniform.
const CAMERA_BYTES: u64 = std::mem::size_of::<CameraUniform>() as u64;

/// A colour attachment that loads as `load` says and keeps what is drawn.
pub(crate) fn stored(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    }
}

/// An open GPU every draw goes through; a clone shares the same device.
#[derive(Clone)]
pub struct GpuRenderer {
    /// The adapter the device was opened on.
    pub adapter: wgpu::Adapter,
    /// The device that makes pipelines, buffers and textures.
    pub device: wgpu::Device,
    /// The device's queue, which takes buffer writes and submissions.
    pub queue: wgpu::Queue,
}

/// A compiled solid made ready to draw into one texture format.
pub struct SolidPipeline {
    pipeline: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl GpuRenderer {
    /// Opens the first adapter wgpu finds (lavapipe counts): Vulkan, Metal
    /// or DX12 first, OpenGL only when none of those has one (probing GL
    /// without a display prints noise). Mesa's Vulkan device-select layer
    /// asks Wayland for the display's GPU and, without a display, prints
    /// `XDG_RUNTIME_DIR` errors: the `tpps` binary sets `NODEVICE_SELECT=1`
    /// before it starts threads; a program embedding the library may too.
    pub fn new() -> Result<GpuRenderer, GpuError> {
        let mut last = None;
        for backends in [wgpu::Backends::PRIMARY, wgpu::Backends::GL] {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            if std::env::var_os("WGPU_BACKEND").is_none() {
                desc.backends = backends;
            }
            match Self::with_instance(&wgpu::Instance::new(desc), None) {
                Err(e @ GpuError::NoAdapter(_)) => last = Some(e),
                other => return other,
            }
        }
        Err(last.expect("at least one backend was tried"))
    }

    /// Whether the adapter rasterises in software on the CPU (lavapipe,
    /// SwiftShader, WARP).
    pub fn is_software(&self) -> bool {
        self.adapter.get_info().device_type == wgpu::DeviceType::Cpu
    }

    /// Opens an adapter that can present to `surface`, when there is one.
    pub fn with_instance(
        instance: &wgpu::Instance,
        surface: Option<&wgpu::Surface>,
    ) -> Result<GpuRenderer, GpuError> {
        pollster::block_on(async {
            let adapter = instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: surface,
                    ..Default::default()
                })
                .await
                .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
            let (device, queue) = adapter
                .request_device(&wgpu::DeviceDescriptor {
                    label: Some("tpps"),
                    // Timestamps, where the adapter has them, time frames
                    // for the benchmarks (`draw_time`); early depth tests
                    // let the proxies' fragments that write depth be culled
                    // first (`render::proxy`).
                    required_features: adapter.features()
                        & (wgpu::Features::TIMESTAMP_QUERY
                            | wgpu::Features::SHADER_EARLY_DEPTH_TEST),
                    required_limits: adapter.limits(),
                    ..Default::default()
                })
                .await
                .map_err(|e| GpuError::Device(e.to_string()))?;
            Ok(GpuRenderer {
                adapter,
                device,
                queue,
            })
        })
    }

    /// The adapter's name and backend, for messages and benchmark tables.
    pub fn adapter_name(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }

    /// The largest texture side the device allows, in pixels: the largest
    /// image it can render.
    pub fn max_texture_size(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }

    /// Creates the pipeline for a ray-casting module: a compiled solid's
    /// (`Compiled::naga_module`), or any module with the skeleton's entry
    /// points and camera uniform.
    /// `tree` is what its `tree` buffer holds (`Compiled::tree`).
    pub fn pipeline(
        &self,
        module: &naga::Module,
        tree: &[TreeNode],
        format: wgpu::TextureFormat,
    ) -> Result<SolidPipeline, GpuError> {
        self.pipeline_from(
            (module, "vs_main"),
            (module, "fs_main"),
            tree,
            format,
            CAMERA_BYTES,
        )
    }

    /// Creates a full-screen pipeline from two stages (module, entry point)
    /// whose bindings are a uniform buffer of `uniform_bytes` at group 0,
    /// binding 0, and where the fragment module reads one, the trees'
    /// storage buffer holding `tree` at [`TREE_BINDING`]: the ray caster's,
    /// or a shader exported elsewhere under the interface of its
    /// destination (the ShaderToy test).
    pub fn pipeline_from(
        &self,
        vertex: (&naga::Module, &str),
        fragment: (&naga::Module, &str),
        tree: &[TreeNode],
        format: wgpu::TextureFormat,
        uniform_bytes: u64,
    ) -> Result<SolidPipeline, GpuError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let shader = |module: &naga::Module| {
            self.device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("tpps solid"),
                    source: wgpu::ShaderSource::Naga(Cow::Owned(module.clone())),
                })
        };
        let (vertex_module, fragment_module) = (shader(vertex.0), shader(fragment.0));
        let pipeline = self
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("tpps ray caster"),
                layout: None,
                vertex: wgpu::VertexState {
                    module: &vertex_module,
                    entry_point: Some(vertex.1),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &fragment_module,
                    entry_point: Some(fragment.1),
                    compilation_options: Default::default(),
                    targets: &[Some(format.into())],
                }),
                multiview_mask: None,
                cache: None,
            });
        // The layout is the stages' own: the trees' binding is in it only
        // where the fragment stage reads it.
        let trees = reads_trees(fragment.0).then(|| tree_buffer(&self.device, tree));
        let (mut buffers, bind_group) = uniforms(
            &self.device,
            &pipeline.get_bind_group_layout(0),
            &[uniform_bytes],
            trees.as_ref(),
        );
        let uniforms = buffers.remove(0);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Failed(e.to_string()));
        }
        Ok(SolidPipeline {
            pipeline,
            uniforms,
            bind_group,
        })
    }

    /// Writes the camera, style and section for the next draw.
    pub fn set_view(&self, pipeline: &SolidPipeline, camera: &Camera, options: &RenderOptions) {
        let uniform = CameraUniform::new(camera, options);
        self.write_uniforms(pipeline, bytemuck::bytes_of(&uniform));
    }

    /// Writes a pipeline's uniform buffer as it is.
    pub fn write_uniforms(&self, pipeline: &SolidPipeline, bytes: &[u8]) {
        self.queue.write_buffer(&pipeline.uniforms, 0, bytes);
    }

    /// Records the full-screen draw of rows `rows` into `view`, with the
    /// pass's timestamps written where asked.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &SolidPipeline,
        view: &wgpu::TextureView,
        width: u32,
        rows: std::ops::Range<u32>,
        clear: bool,
        timestamps: Option<wgpu::RenderPassTimestampWrites>,
    ) {
        let load = if clear {
            wgpu::LoadOp::Clear(wgpu::Color::BLACK)
        } else {
            wgpu::LoadOp::Load
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("tpps"),
            color_attachments: &[Some(stored(view, load))],
            depth_stencil_attachment: None,
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline.pipeline);
        pass.set_bind_group(0, &pipeline.bind_group, &[]);
        pass.set_scissor_rect(0, rows.start, width, rows.end - rows.start);
        pass.draw(0..3, 0..1);
    }

    /// Renders with a pipeline made earlier (benchmarks render many frames).
    pub fn render_with(
        &self,
        pipeline: &SolidPipeline,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, GpuError> {
        self.set_view(pipeline, camera, options);
        self.draw_image(pipeline, camera.width, camera.height, progress)
    }

    /// Draws a pipeline, with the uniforms it was last given, into a new
    /// image of this size and reads it back.
    pub fn draw_image(
        &self,
        pipeline: &SolidPipeline,
        width: u32,
        height: u32,
        progress: &Progress,
    ) -> Result<Image, GpuError> {
        let max = self.max_texture_size();
        if width > max || height > max {
            return Err(GpuError::TooLarge { width, height, max });
        }
        // Both made before drawing: out of memory fails before the work.
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let texture = self.target(width, height);
        let readback = self.readback(width, height);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Failed(e.to_string()));
        }
        self.draw_bands(pipeline, &texture, None, progress)?;
        self.read_through(&texture, &readback)
    }

    /// Reads an RGBA8 `texture` (made with `COPY_SRC`: a caller's target,
    /// say, after drawing an embedded solid into it) back into an image.
    pub fn read_image(&self, texture: &wgpu::Texture) -> Result<Image, GpuError> {
        let rgba8 = matches!(
            texture.format(),
            wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb
        );
        if !rgba8 || !texture.usage().contains(wgpu::TextureUsages::COPY_SRC) {
            return Err(GpuError::Failed(format!(
                "an image is read back from an RGBA8 texture made with COPY_SRC, not {:?} with {:?}",
                texture.format(),
                texture.usage()
            )));
        }
        self.read_through(texture, &self.readback(texture.width(), texture.height()))
    }

    /// A buffer to read an RGBA8 image of this size back through.
    fn readback(&self, width: u32, height: u32) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tpps readback"),
            size: row_bytes(width) as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        })
    }

    /// [`GpuRenderer::read_image`] through a buffer made for it.
    fn read_through(
        &self,
        texture: &wgpu::Texture,
        readback: &wgpu::Buffer,
    ) -> Result<Image, GpuError> {
        let (width, height) = (texture.width(), texture.height());
        let row_bytes = row_bytes(width);
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row_bytes),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let rgba = self.read(readback, |data| {
            let mut rgba = Vec::with_capacity((4 * width * height) as usize);
            for row in data.chunks(row_bytes as usize) {
                rgba.extend_from_slice(&row[..(4 * width) as usize]);
            }
            rgba
        })?;
        Ok(Image {
            width,
            height,
            rgba,
        })
    }

    /// Draws a pipeline into `texture` band by band (`BAND_ROWS` rows a
    /// submission), band k writing timestamps 2k and 2k + 1 into `queries`
    /// where given.
    fn draw_bands(
        &self,
        pipeline: &SolidPipeline,
        texture: &wgpu::Texture,
        queries: Option<&wgpu::QuerySet>,
        progress: &Progress,
    ) -> Result<(), GpuError> {
        let (width, height) = (texture.width(), texture.height());
        let view = texture.create_view(&Default::default());
        for band in 0..height.div_ceil(BAND_ROWS) {
            let rows = band * BAND_ROWS..((band + 1) * BAND_ROWS).min(height);
            let timestamps = queries.map(|query_set| wgpu::RenderPassTimestampWrites {
                query_set,
                beginning_of_pass_write_index: Some(2 * band),
                end_of_pass_write_index: Some(2 * band + 1),
            });
            let mut encoder = self.device.create_command_encoder(&Default::default());
            let count = (rows.end - rows.start) as u64;
            self.draw(
                &mut encoder,
                pipeline,
                &view,
                width,
                rows,
                band == 0,
                timestamps,
            );
            self.queue.submit([encoder.finish()]);
            self.wait()?;
            progress.advance(count);
        }
        Ok(())
    }

    /// An image to draw into, and to copy from.
    fn target(&self, width: u32, height: u32) -> wgpu::Texture {
        attachment(
            &self.device,
            (width, height),
            FORMAT,
            wgpu::TextureUsages::COPY_SRC,
        )
    }

    /// The GPU's own time for drawing a pipeline (with the uniforms it was
    /// last given) over an image of this size, band by band as
    /// `draw_image` does: the sum of each band's pass, from timestamp
    /// queries. None when the device has no timestamps.
    pub fn draw_time(
        &self,
        pipeline: &SolidPipeline,
        width: u32,
        height: u32,
    ) -> Result<Option<std::time::Duration>, GpuError> {
        if !self
            .device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
        {
            return Ok(None);
        }
        let bands = height.div_ceil(BAND_ROWS);
        let queries = self.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("tpps timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: 2 * bands,
        });
        let bytes = 16 * bands as u64;
        let buffer = |usage| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("tpps timestamps"),
                size: bytes,
                usage,
                mapped_at_creation: false,
            })
        };
        let resolved = buffer(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC);
        let readback = buffer(wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
        let texture = self.target(width, height);
        self.draw_bands(pipeline, &texture, Some(&queries), &Progress::hidden())?;
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.resolve_query_set(&queries, 0..2 * bands, &resolved, 0);
        encoder.copy_buffer_to_buffer(&resolved, 0, &readback, 0, bytes);
        self.queue.submit([encoder.finish()]);
        let ticks: Vec<u64> = self.read(&readback, |data| {
            data.chunks(8)
                .map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes a timestamp")))
                .collect()
        })?;
        let total: u64 = ticks.chunks(2).map(|t| t[1].saturating_sub(t[0])).sum();
        let nanoseconds = total as f64 * self.queue.get_timestamp_period() as f64;
        Ok(Some(std::time::Duration::from_secs_f64(nanoseconds * 1e-9)))
    }

    /// Maps a readback buffer once the GPU is done with it and hands its
    /// bytes to `f`.
    pub(crate) fn read<T>(
        &self,
        buffer: &wgpu::Buffer,
        f: impl FnOnce(&[u8]) -> T,
    ) -> Result<T, GpuError> {
        let slice = buffer.slice(..);
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = sender.send(r);
        });
        self.wait()?;
        receiver
            .recv()
            .map_err(|e| GpuError::Failed(e.to_string()))?
            .map_err(|e| GpuError::Failed(e.to_string()))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| GpuError::Failed(e.to_string()))?;
        let result = f(&data);
        drop(data);
        buffer.unmap();
        Ok(result)
    }

    /// Blocks until the GPU has finished what was submitted.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Failed(e.to_string()))
    }
}

/// The binding (in group 0) of the skeleton's `tree`: the enclosure trees
/// of the searched surfaces, a read-only storage buffer of `TreeNode`s.
pub const TREE_BINDING: u32 = 2;

/// The trees' buffer of `module`, if it has one.
fn trees_global(module: &naga::Module) -> Option<naga::Handle<naga::GlobalVariable>> {
    module.global_variables.iter().find_map(|(handle, g)| {
        g.binding
            .as_ref()
            .is_some_and(|b| b.group == 0 && b.binding == TREE_BINDING)
            .then_some(handle)
    })
}

/// Whether `module` reads the trees' buffer.
pub(crate) fn reads_trees(module: &naga::Module) -> bool {
    trees_global(module).is_some()
}

/// The entry points of `module` that read the trees' buffer: a pipeline
/// laid out from its stages has the binding only then.
pub(crate) fn entries_reading_trees(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
) -> Vec<String> {
    let Some(trees) = trees_global(module) else {
        return Vec::new();
    };
    module
        .entry_points
        .iter()
        .enumerate()
        .filter(|&(k, _)| !info.get_entry_point(k)[trees].is_empty())
        .map(|(_, e)| e.name.clone())
        .collect()
}

/// The trees' storage buffer holding `nodes` (`Compiled::tree`,
/// `CompiledScene::tree`); one zero node where there are none (a binding
/// holds something).
pub fn tree_buffer(device: &wgpu::Device, nodes: &[TreeNode]) -> wgpu::Buffer {
    let empty = [TreeNode::default()];
    let nodes = if nodes.is_empty() { &empty[..] } else { nodes };
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("tpps enclosure trees"),
        contents: bytemuck::cast_slice(nodes),
        usage: wgpu::BufferUsages::STORAGE,
    })
}

/// The trees' entry of an explicit bind group layout, for the fragment
/// stage.
pub(crate) fn tree_layout_entry() -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: TREE_BINDING,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<TreeNode>() as u64),
        },
        count: None,
    }
}

/// Uniform buffers of these sizes (writable by the queue) at bindings 0,
/// 1, … of a bind group of `layout`, and `trees` at [`TREE_BINDING`]
/// where given: a solid's bindings.
pub(crate) fn uniforms(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    sizes: &[u64],
    trees: Option<&wgpu::Buffer>,
) -> (Vec<wgpu::Buffer>, wgpu::BindGroup) {
    let buffers: Vec<wgpu::Buffer> = sizes
        .iter()
        .map(|&size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("tpps uniforms"),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })
        .collect();
    let tree = trees.map(|buffer| (TREE_BINDING, buffer));
    let entries: Vec<wgpu::BindGroupEntry> = (0..)
        .zip(&buffers)
        .chain(tree)
        .map(|(binding, buffer)| wgpu::BindGroupEntry {
            binding,
            resource: buffer.as_entire_binding(),
        })
        .collect();
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("tpps uniforms"),
        layout,
        entries: &entries,
    });
    (buffers, bind_group)
}

/// The bytes of one row of an RGBA8 image as a copy to a buffer lays it
/// out (padded to `COPY_BYTES_PER_ROW_ALIGNMENT`).
fn row_bytes(width: u32) -> u32 {
    (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

impl CameraUniform {
    /// The uniform for a camera and the look of `options`.
    pub fn new(camera: &Camera, options: &RenderOptions) -> CameraUniform {
        let size = (camera.width as f64, camera.height as f64);
        CameraUniform::with_frame(camera.eye, &camera.frame(), camera.focal, size, options)
    }

    /// The uniform for an eye with this frame, focal length (in image
    /// heights) and image size (in pixels), and the look of `options`.
    pub fn with_frame(
        eye: DVec3,
        frame: &Frame,
        focal: f64,
        (width, height): (f64, f64),
        options: &RenderOptions,
    ) -> CameraUniform {
        let style = &options.style;
        let [key, fill] = style.lights(frame);
        let v4 = |v: DVec3, w: f64| v.as_vec3().extend(w as f32).to_array();
        CameraUniform {
            eye: v4(eye, focal),
            right: v4(frame.right, width),
            up: v4(frame.up, height),
            forward: v4(frame.forward, style.ambient),
            color: v4(DVec3::from(style.color), 1.0),
            background: v4(DVec3::from(style.background), 1.0),
            section: options.section.map_or([0.0; 4], |p| v4(p.normal, p.offset)),
            mode: [
                options.shade as u32,
                options.samples.max(1),
                options.section.is_some() as u32,
                options.heat_scale.unwrap_or(HEAT_MAX).max(1),
            ],
            key_light: v4(key, 0.0),
            fill_light: v4(fill, 0.0),
        }
    }
}

/// A 2D render attachment of this size and format, also usable as `usage`
/// says.
pub(crate) fn attachment(
    device: &wgpu::Device,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("tpps target"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
        view_formats: &[],
    })
}

#[cfg(test)]
mod tests {
    use super::CameraUniform;
    use std::mem::size_of;

    /// The Rust struct and the skeleton's WGSL struct, laid out by naga as
    /// a uniform: the same size, each member at the same offset; the
    /// generated files' interface comment names the same fields.
    #[test]
    fn camera_uniform_matches_the_skeleton() {
        let names = crate::look::CAMERA_FIELDS.map(|(name, _)| name);
        assert_eq!(
            crate::shader::skeleton_layout("Camera"),
            (
                size_of::<CameraUniform>(),
                names
                    .map(String::from)
                    .into_iter()
                    .zip(CameraUniform::FIELD_OFFSETS)
                    .collect()
            )
        );
    }
}
