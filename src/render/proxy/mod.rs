//! The exact method on the GPU at the cost of the pixels the solid covers:
//! the plan's proxies (`plan::proxy`: a shell around each curved or flat
//! face, boxes around the bilinear faces and the fold's cells, the plane
//! faces' outlines) drawn in one depth-tested pass, each fragment solving
//! its own surface and writing the exact depth of its root
//! (`shaders/proxy.wgsl`); where a shell's fragment proved nothing and is
//! nearest, a last pass runs the whole search (`fs_main`) on those pixels
//! alone, by the stencil the marks set, over the screen tiles that hold a
//! mark (few: a ray beyond a silhouette is a proven miss). The picture is the
//! full-screen method's (but where a ray grazes the silhouette: see
//! `shaders/proxy.wgsl`); where the eye is inside a proxy, or a section or
//! supersampling is asked, every pixel runs the whole search. A software
//! rasteriser runs both sides of every branch, so the fragments are built
//! for one shading mode and one surface each: a pipeline a surface, a
//! mode's made when a frame first asks for it (on a thread for an
//! interactive frame, which the whole search draws meanwhile).

use crate::look::ShadeMode;
use crate::plan::proxy::{self, Outline, Proxy, Shell};
use crate::render::camera::Camera;
use crate::render::gpu::{CameraUniform, GpuError, GpuRenderer, BAND_ROWS};
use crate::render::{Image, Progress, RenderOptions};
use crate::Compiled;
use std::borrow::Cow;
use std::sync::{Arc, Condvar, Mutex};

mod pass;
mod vertex;

pub use pass::Making;
use pass::{pass_pipelines, runs, Kind, PassMaker, PassState, Passes};
use vertex::{
    PolygonCorner, ProxyInstance, ShellVertex, BOX_ATTRIBUTES, POLYGON_ATTRIBUTES, SHELL_ATTRIBUTES,
};

/// The proxy pass's second target: 1 where the whole search must run.
const MARKS: wgpu::TextureFormat = wgpu::TextureFormat::R8Uint;
/// The proxy pass's depth, reversed (`project` in the skeleton).
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The full-screen pass's stencil: `SEARCHED` where the search runs.
const STENCIL: wgpu::TextureFormat = wgpu::TextureFormat::Stencil8;
const SEARCHED: u32 = 1;
/// A compiled solid's proxies and the pipelines that draw them into images of
/// one colour format.
pub struct ProxyPipeline {
    /// The proxy pass's makings: its layout (the camera, and the tiles it
    /// marks), and the kinds of proxy there are, in the order drawn: the
    /// outlines, the shells' triangles, the boxes (instances).
    maker: PassMaker,
    /// Whether a shell is among them (its fragments may mark pixels).
    marking: bool,
    /// The proxy pass of each shading mode (its fragments built for it:
    /// `Compiled::proxy_module`), made when a frame first asks for it
    /// (`prepare`).
    passes: Arc<Passes>,
    /// The marks' stencil and the search over the marked tiles; the search
    /// over the whole image.
    mark: wgpu::RenderPipeline,
    search_marked: wgpu::RenderPipeline,
    search: wgpu::RenderPipeline,
    marking_layout: wgpu::BindGroupLayout,
    marks_layout: wgpu::BindGroupLayout,
    /// What the eye must be outside of for the proxies to draw the frame.
    proxies: Vec<Proxy>,
    outlines: Vec<Outline>,
    /// None where a face has no shell (its point is not finite on the
    /// shell's grid): every frame searches.
    shelled: Option<Vec<Shell>>,
    /// The sphere the eye must be outside of.
    bounds: crate::geom::Sphere,
    radius: f64,
    uniforms: wgpu::Buffer,
    camera_group: wgpu::BindGroup,
}

/// The proxy pass's textures for images of one size, and its marked tiles
/// (`marked_tiles` in the skeleton).
pub struct ProxyTargets {
    size: (u32, u32),
    marks: wgpu::TextureView,
    depth: wgpu::TextureView,
    stencil: wgpu::TextureView,
    tiles: wgpu::Buffer,
    /// The tiles as the proxy pass writes them.
    marking_group: wgpu::BindGroup,
    /// The marks and the tiles as the last passes read them.
    marks_group: wgpu::BindGroup,
}

impl ProxyTargets {
    /// The image size they are for.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// How many tiles (of `plan::proxy::MARK_TILE` pixels a side) the last
    /// proxy pass drawn into these targets marked: where its fragments
    /// left pixels to the whole search.
    pub fn marked_tiles(&self, gpu: &GpuRenderer) -> Result<usize, GpuError> {
        let size = self.tiles.size();
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tpps marked tiles readback"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(&self.tiles, 0, &readback, 0, size);
        gpu.queue.submit([encoder.finish()]);
        gpu.read(&readback, |data| {
            data.chunks_exact(4)
                .filter(|tile| tile.iter().any(|&byte| byte != 0))
                .count()
        })
    }
}

/// Whether a frame runs the proxies, or sends every pixel to the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Route {
    /// The proxies draw the frame, the search the pixels they mark.
    Proxies,
    /// No proxy can mark a pixel (the boundary has no curved or flat
    /// face): the proxy pass alone.
    Forward,
    /// The eye is inside a proxy (its rays may start past where they
    /// would cross it) or the solid's bounding sphere, a face has no
    /// shell, or the options ask for a section or supersampling: the
    /// whole search everywhere.
    Search,
}

/// The proxy stages of `compiled` with its fragments shading in `shade`
/// (and solving `surface` alone, where it is given),
/// as a module of `device` (without early depth tests where the device has
/// none).
fn proxy_shader(
    device: &wgpu::Device,
    compiled: &Compiled,
    (shade, surface): (ShadeMode, Option<u32>),
) -> Result<wgpu::ShaderModule, GpuError> {
    let mut module = compiled.proxy_module(shade, surface).map_err(|d| {
        let messages: Vec<String> = d.0.iter().map(|d| d.message.clone()).collect();
        GpuError::Failed(messages.join("; "))
    })?;
    if !device
        .features()
        .contains(wgpu::Features::SHADER_EARLY_DEPTH_TEST)
    {
        for entry in &mut module.entry_points {
            entry.early_depth_test = None;
        }
    }
    Ok(device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("tpps proxies"),
        source: wgpu::ShaderSource::Naga(Cow::Owned(module)),
    }))
}

impl ProxyPipeline {
    /// Builds the proxies of `compiled` (the exact method) and the pipelines
    /// that draw them, the last into `format`; the proxy pass for the
    /// default shading (the others' when a frame first asks).
    pub fn new(
        gpu: &GpuRenderer,
        compiled: &Compiled,
        format: wgpu::TextureFormat,
    ) -> Result<ProxyPipeline, GpuError> {
        ProxyPipeline::new_while(gpu, compiled, format, &|| true)
    }

    /// [`ProxyPipeline::new`] on a thread for something that may go before
    /// it is done: `GpuError::Abandoned` where `wanted` turns false between
    /// its pipelines (each a shader compiled, the most of its time).
    pub fn new_while(
        gpu: &GpuRenderer,
        compiled: &Compiled,
        format: wgpu::TextureFormat,
        wanted: &dyn Fn() -> bool,
    ) -> Result<ProxyPipeline, GpuError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = proxy_shader(device, compiled, (ShadeMode::default(), None))?;
        let entry = |binding, visibility, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility,
            ty,
            count: None,
        };
        let layout = |entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("tpps proxies"),
                entries,
            })
        };
        // The camera, and the trees the whole search reads.
        let camera_layout = layout(&[
            entry(
                0,
                wgpu::ShaderStages::VERTEX_FRAGMENT,
                wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            ),
            super::gpu::tree_layout_entry(),
        ]);
        let tiles = |read_only| wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let marking_layout = layout(&[entry(1, wgpu::ShaderStages::FRAGMENT, tiles(false))]);
        let marks_layout = layout(&[
            entry(
                0,
                wgpu::ShaderStages::FRAGMENT,
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Uint,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
            ),
            entry(2, wgpu::ShaderStages::VERTEX, tiles(true)),
        ]);
        let pipeline_layout = |groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("tpps proxies"),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let forward = pipeline_layout(&[Some(&camera_layout), Some(&marking_layout)]);
        let radius = compiled.solid.bounds().radius;
        let plan = compiled.plan();
        let outlines = proxy::outlines(plan, radius);
        let corners: Vec<PolygonCorner> = outlines.iter().flat_map(PolygonCorner::of).collect();
        let polygons = Kind::new(
            device,
            (("vs_polygon", "fs_polygon"), &POLYGON_ATTRIBUTES, None),
            &corners,
            (
                wgpu::VertexStepMode::Vertex,
                vec![(None, 0..corners.len() as u32)],
            ),
        );
        let shelled = proxy::shells(compiled.plan(), &compiled.solid);
        let triangles: Vec<ShellVertex> = shelled
            .iter()
            .flatten()
            .flat_map(Shell::corners)
            .flatten()
            .map(|c| ShellVertex::from(&c))
            .collect();
        // A ray enters each prism that holds its root before the root (the
        // eye is outside every prism, else the frame searches): their front
        // faces are where rays enter. A prism whose normals all face away is
        // not drawn (`vs_shell`): the eye must be outside the solid, which
        // it is outside the bounding sphere.
        let shells = Kind::new(
            device,
            (
                ("vs_shell", "fs_shell"),
                &SHELL_ATTRIBUTES,
                Some(wgpu::Face::Back),
            ),
            &triangles,
            (
                wgpu::VertexStepMode::Vertex,
                runs(triangles.iter().map(|v| v.surface)),
            ),
        );
        let marking = shells.is_some();
        let proxies = proxy::proxies(plan, radius);
        let instances: Vec<ProxyInstance> = proxies.iter().map(ProxyInstance::from).collect();
        // The eye is outside every box drawn (else the frame searches): its
        // front faces are where rays enter.
        let boxes = Kind::new(
            device,
            (
                ("vs_proxy", "fs_box"),
                &BOX_ATTRIBUTES,
                Some(wgpu::Face::Back),
            ),
            &instances,
            (
                wgpu::VertexStepMode::Instance,
                runs(instances.iter().map(|p| p.id >> (2 * proxy::AXIS_BITS))),
            ),
        );
        let kinds: Vec<Kind> = [polygons, shells, boxes].into_iter().flatten().collect();
        // The whole search's module: the compiled solid's own.
        let full = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("tpps solid"),
            source: wgpu::ShaderSource::Naga(Cow::Owned(compiled.naga_module().clone())),
        });
        // The last passes: the marks' stencil and the search, over the
        // marked tiles (`vs_tile`) or the whole image (`vs_main`).
        let last_pass = |layout: &wgpu::PipelineLayout,
                         (vertex_module, vertex_entry),
                         (module, entry_point),
                         (compare, pass_op, write_mask)| {
            let face = wgpu::StencilFaceState {
                compare,
                fail_op: wgpu::StencilOperation::Keep,
                depth_fail_op: wgpu::StencilOperation::Keep,
                pass_op,
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry_point),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: vertex_module,
                    entry_point: Some(vertex_entry),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: STENCIL,
                    depth_write_enabled: Some(false),
                    depth_compare: Some(wgpu::CompareFunction::Always),
                    stencil: wgpu::StencilState {
                        front: face,
                        back: face,
                        read_mask: 0xff,
                        write_mask: 0xff,
                    },
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(entry_point),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        if !wanted() {
            return Err(GpuError::Abandoned);
        }
        let marked = pipeline_layout(&[Some(&camera_layout), Some(&marks_layout)]);
        let mark = last_pass(
            &marked,
            (&module, "vs_tile"),
            (&module, "fs_mark"),
            (
                wgpu::CompareFunction::Always,
                wgpu::StencilOperation::Replace,
                wgpu::ColorWrites::empty(),
            ),
        );
        let searched = (
            wgpu::CompareFunction::Equal,
            wgpu::StencilOperation::Keep,
            wgpu::ColorWrites::ALL,
        );
        let search_marked = last_pass(&marked, (&module, "vs_tile"), (&full, "fs_main"), searched);
        let search = last_pass(
            &pipeline_layout(&[Some(&camera_layout)]),
            (&full, "vs_main"),
            (&full, "fs_main"),
            searched,
        );
        let trees = super::gpu::tree_buffer(device, compiled.tree());
        let (mut buffers, camera_group) = super::gpu::uniforms(
            device,
            &camera_layout,
            &[std::mem::size_of::<CameraUniform>() as u64],
            Some(&trees),
        );
        let uniforms = buffers.remove(0);
        let shade = ShadeMode::default();
        let pass = pass_pipelines(
            device,
            (&forward, format),
            |surface| match (wanted(), surface) {
                (false, _) => Err(GpuError::Abandoned),
                (true, None) => Ok(module.clone()),
                (true, Some(_)) => proxy_shader(device, compiled, (shade, surface)),
            },
            &kinds,
        )?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Failed(e.to_string()));
        }
        let mut passes = ShadeMode::ALL.map(|_| PassState::Absent);
        passes[ShadeMode::default() as usize] = PassState::Made(pass);
        Ok(ProxyPipeline {
            maker: PassMaker {
                device: device.clone(),
                layout: forward,
                format,
                compiled: Arc::new(compiled.clone()),
                kinds,
            },
            marking,
            passes: Arc::new(Passes {
                states: Mutex::new(passes),
                settled: Condvar::new(),
            }),
            mark,
            search_marked,
            search,
            marking_layout,
            marks_layout,
            proxies,
            outlines,
            shelled,
            bounds: compiled.solid.bounds().sphere(),
            radius,
            uniforms,
            camera_group,
        })
    }

    /// Whether the proxy pass of `shade` is made; where it is not, it is
    /// made here (`Making::Wait`, or waited for where a thread is making
    /// it), or on a thread (`Making::Meanwhile`, false till it is made).
    fn prepare(&self, shade: ShadeMode, making: Making) -> bool {
        let mut states = self.passes.states();
        loop {
            match (&states[shade as usize], making) {
                (PassState::Made(_), _) => return true,
                (PassState::Failed, _) | (PassState::Making, Making::Meanwhile) => return false,
                (PassState::Making, Making::Wait) => {
                    states = self
                        .passes
                        .settled
                        .wait(states)
                        .unwrap_or_else(|e| e.into_inner())
                }
                (PassState::Absent, Making::Wait) => {
                    let made = self.maker.make(shade, &|| true);
                    states[shade as usize] = made.map_or(PassState::Failed, PassState::Made);
                }
                (PassState::Absent, Making::Meanwhile) => {
                    states[shade as usize] = PassState::Making;
                    let (maker, passes) = (self.maker.clone(), Arc::downgrade(&self.passes));
                    std::thread::spawn(move || {
                        // Given up once the pipeline is dropped (a file
                        // reloaded, the window closed).
                        let made = maker.make(shade, &|| passes.strong_count() > 0);
                        if let Some(passes) = passes.upgrade() {
                            passes.states()[shade as usize] =
                                made.map_or(PassState::Failed, PassState::Made);
                            passes.settled.notify_all();
                        }
                    });
                    return false;
                }
            }
        }
    }

    /// How many triangles the proxy pass draws.
    pub fn triangles(&self) -> usize {
        self.maker
            .kinds
            .iter()
            .flat_map(|k| {
                k.draws.iter().map(|(_, range)| match k.step_mode {
                    wgpu::VertexStepMode::Vertex => range.len() / 3,
                    wgpu::VertexStepMode::Instance => 12 * range.len(),
                })
            })
            .sum()
    }

    /// The textures of the proxy pass for images of this size.
    pub fn targets(&self, gpu: &GpuRenderer, (width, height): (u32, u32)) -> ProxyTargets {
        let texture = |format, usage| {
            super::gpu::attachment(&gpu.device, (width, height), format, usage)
                .create_view(&Default::default())
        };
        let none = wgpu::TextureUsages::empty();
        let marks = texture(MARKS, wgpu::TextureUsages::TEXTURE_BINDING);
        let tiles = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tpps marked tiles"),
            size: {
                let [across, down] = tile_grid((width, height));
                4 * u64::from(across * down)
            },
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let group = |layout, entries: &[wgpu::BindGroupEntry]| {
            gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("tpps proxies"),
                layout,
                entries,
            })
        };
        let tiles_at = |binding| wgpu::BindGroupEntry {
            binding,
            resource: tiles.as_entire_binding(),
        };
        let marking_group = group(&self.marking_layout, &[tiles_at(1)]);
        let marks_group = group(
            &self.marks_layout,
            &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&marks),
                },
                tiles_at(2),
            ],
        );
        ProxyTargets {
            size: (width, height),
            marks,
            depth: texture(DEPTH, none),
            stencil: texture(STENCIL, none),
            tiles,
            marking_group,
            marks_group,
        }
    }

    /// Writes the camera, style and section for the next frame, and says
    /// how it is drawn; where the proxy pass of its shading mode is not
    /// made yet, `making` says whether the frame waits for it.
    pub fn set_view(
        &self,
        gpu: &GpuRenderer,
        camera: &Camera,
        options: &RenderOptions,
        making: Making,
    ) -> Route {
        let uniform = CameraUniform::new(camera, options);
        gpu.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniform));
        // The near plane clips what lies that close to the eye.
        let margin = proxy::NEAR * self.radius;
        let eye = camera.eye;
        let Some(shelled) = &self.shelled else {
            return Route::Search;
        };
        let inside = self.proxies.iter().any(|p| p.holds(eye, margin))
            || self.outlines.iter().any(|o| o.near(eye, margin))
            || shelled.iter().any(|s| s.near(eye, margin))
            || (self.bounds.center - eye).length() <= self.bounds.radius + margin;
        // A proxy pass that cannot be made for the mode (or is being
        // made): the search draws the frame as well.
        if inside
            || options.section.is_some()
            || options.samples > 1
            || !self.prepare(options.shade, making)
        {
            Route::Search
        } else if !self.marking {
            Route::Forward
        } else {
            Route::Proxies
        }
    }

    /// Records the proxy pass of a `Proxies` or `Forward` frame into
    /// `view`, shaded in `shade` over what a miss shows (`miss`, in that
    /// shading), and its marks into `targets`: after `set_view` said so
    /// for `shade` (which makes its pipelines; without them, nothing is
    /// drawn).
    pub fn draw_proxies(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &ProxyTargets,
        view: &wgpu::TextureView,
        (shade, miss): (ShadeMode, wgpu::Color),
    ) {
        let states = self.passes.states();
        let PassState::Made(pipelines) = &states[shade as usize] else {
            return;
        };
        encoder.clear_buffer(&targets.tiles, 0, None);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("tpps proxies"),
            color_attachments: &[
                Some(super::gpu::stored(view, wgpu::LoadOp::Clear(miss))),
                Some(super::gpu::stored(
                    &targets.marks,
                    wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                )),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.camera_group, &[]);
        pass.set_bind_group(1, &targets.marking_group, &[]);
        for (kind, pipelines) in self.maker.kinds.iter().zip(pipelines) {
            pass.set_vertex_buffer(0, kind.buffer.slice(..));
            for ((_, range), pipeline) in kind.draws.iter().zip(pipelines) {
                pass.set_pipeline(pipeline);
                match kind.step_mode {
                    wgpu::VertexStepMode::Vertex => pass.draw(range.clone(), 0..1),
                    wgpu::VertexStepMode::Instance => pass.draw(0..36, range.clone()),
                }
            }
        }
    }

    /// Records the full-screen pass over rows `rows` of `view`: for
    /// `Proxies`, after `draw_proxies`, the search where the marks are; for
    /// `Search`, the search everywhere (clearing `view` first where
    /// `clear`).
    pub fn draw_search(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &ProxyTargets,
        view: &wgpu::TextureView,
        rows: std::ops::Range<u32>,
        (route, clear): (Route, bool),
    ) {
        let load = match route == Route::Search && clear {
            true => wgpu::LoadOp::Clear(wgpu::Color::BLACK),
            false => wgpu::LoadOp::Load,
        };
        let everywhere = route == Route::Search;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("tpps search"),
            color_attachments: &[Some(super::gpu::stored(view, load))],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.stencil,
                depth_ops: None,
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(if everywhere { SEARCHED } else { 0 }),
                    store: wgpu::StoreOp::Store,
                }),
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_scissor_rect(0, rows.start, targets.size.0, rows.end - rows.start);
        pass.set_stencil_reference(SEARCHED);
        pass.set_bind_group(0, &self.camera_group, &[]);
        if everywhere {
            pass.set_pipeline(&self.search);
            pass.draw(0..3, 0..1);
        } else {
            // The rows of tiles that `rows` cross, six vertices a tile.
            let [across, _] = tile_grid(targets.size);
            let tiles = 6 * across * (rows.start / proxy::MARK_TILE)
                ..6 * across * rows.end.div_ceil(proxy::MARK_TILE);
            pass.set_bind_group(1, &targets.marks_group, &[]);
            pass.set_pipeline(&self.mark);
            pass.draw(tiles.clone(), 0..1);
            pass.set_pipeline(&self.search_marked);
            pass.draw(tiles, 0..1);
        }
    }

    /// Records one frame of `camera`'s image into `view` by `route` (what
    /// `set_view` said), the full-screen pass over rows `rows`.
    pub fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &ProxyTargets,
        view: &wgpu::TextureView,
        (camera, options): (&Camera, &RenderOptions),
        route: Route,
    ) {
        if route != Route::Search {
            let miss = miss_color(camera, options);
            self.draw_proxies(encoder, targets, view, (options.shade, miss));
        }
        if route != Route::Forward {
            self.draw_search(encoder, targets, view, 0..camera.height, (route, true));
        }
    }

    /// Renders one image as `camera` sees it: the proxies and the search on
    /// their marks in one submission, the search everywhere band by band
    /// (`BAND_ROWS` rows a submission, as the full-screen pipeline draws).
    pub fn render(
        &self,
        gpu: &GpuRenderer,
        camera: &Camera,
        options: &RenderOptions,
        progress: &Progress,
    ) -> Result<Image, GpuError> {
        let (width, height) = (camera.width, camera.height);
        let max = gpu.max_texture_size();
        if width > max || height > max {
            return Err(GpuError::TooLarge { width, height, max });
        }
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let image = super::embed::target(&gpu.device, (width, height), super::gpu::FORMAT);
        let targets = self.targets(gpu, (width, height));
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Failed(e.to_string()));
        }
        let route = self.set_view(gpu, camera, options, Making::Wait);
        let view = image.create_view(&Default::default());
        if route != Route::Search {
            // The search runs on the marked tiles alone: one submission (a
            // software rasteriser loads and stores the whole image in each).
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            self.draw(&mut encoder, &targets, &view, (camera, options), route);
            gpu.queue.submit([encoder.finish()]);
            progress.advance(height as u64);
            return gpu.read_image(&image);
        }
        for band in 0..height.div_ceil(BAND_ROWS) {
            let rows = band * BAND_ROWS..((band + 1) * BAND_ROWS).min(height);
            let count = (rows.end - rows.start) as u64;
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            self.draw_search(&mut encoder, &targets, &view, rows, (route, band == 0));
            gpu.queue.submit([encoder.finish()]);
            gpu.wait()?;
            progress.advance(count);
        }
        gpu.read_image(&image)
    }
}

/// How many tiles of `proxy::MARK_TILE` pixels cover an image of this
/// size, across and down (`tiles_across` in the skeleton).
fn tile_grid((width, height): (u32, u32)) -> [u32; 2] {
    [width, height].map(|side| side.div_ceil(proxy::MARK_TILE))
}

/// What a miss shows in `options`' shading (the background, or a miss's
/// code in the ids, counts and depth modes), as the CPU renderer shades it:
/// the clear colour of a `Forward` frame.
pub fn miss_color(camera: &Camera, options: &RenderOptions) -> wgpu::Color {
    use super::shading::{depth_bytes, shade, Hit};
    let bytes = match options.shade {
        super::ShadeMode::Depth => depth_bytes(&Hit::MISS),
        _ => {
            let lights = options.style.lights(&camera.frame());
            let [r, g, b] = shade(&Hit::MISS, &lights, options)
                .to_array()
                .map(super::to_byte);
            [r, g, b, 255]
        }
    };
    let [r, g, b, a] = bytes.map(|c| c as f64 / 255.0);
    wgpu::Color { r, g, b, a }
}
