//! The exact method on the GPU at the cost of the pixels the solid covers:
//! the plan's proxies (`plan::proxy`, boxes around the parts of its
//! boundary) rasterised in three passes that tell each pixel which part
//! its ray meets first and where the nearest other parts begin, then one
//! full-screen pass that searches that part (and, where needed, its ring;
//! `shaders/proxy.wgsl`); where that proves nothing, a last full-screen
//! pass runs the whole search (`fs_main`) on those pixels alone, culled by
//! the stencil the others set. The picture is the full-screen method's (but
//! where a ray grazes the silhouette: see `shaders/proxy.wgsl`); where a box
//! holds the eye, or a section or supersampling is asked, every
//! pixel runs the whole search.

use super::camera::Camera;
use super::embed::depth_pass;
use super::gpu::{CameraUniform, GpuError, GpuRenderer, BAND_ROWS};
use super::{Image, Progress, RenderOptions};
use crate::plan::proxy::{self, Outline, Proxy};
use crate::Compiled;
use std::borrow::Cow;

/// The first pass's target: the id of the nearest box's part.
const NEAREST: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The ring and beyond passes' target: where the ray enters the nearest box
/// of each (red, green).
const BEYOND: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;
/// The proxy passes' depth, reversed (`vs_proxy`).
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The full-screen passes' stencil: 1 where the proxies resolved the pixel.
const STENCIL: wgpu::TextureFormat = wgpu::TextureFormat::Stencil8;
const RESOLVED: u32 = 1;

/// One box as `vs_proxy` reads it (`Proxy` in the skeleton), per instance.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct ProxyInstance {
    centre: [f32; 3],
    axes: [[f32; 3]; 3],
    lo: [f32; 3],
    hi: [f32; 3],
    id: u32,
}

/// One corner of an outline's triangles as `vs_polygon` reads it
/// (`PolygonVertex` in the skeleton), with its face's plane and edges.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct PolygonCorner {
    position: [f32; 3],
    id: u32,
    plane: [f32; 4],
    edges: [[f32; 4]; 4],
}

impl PolygonCorner {
    /// The corners of an outline's two triangles (a convex quadrilateral's
    /// fan).
    fn of(outline: &Outline) -> [PolygonCorner; 6] {
        let polygon = &outline.polygon;
        let v4 = |v: crate::geom::DVec3, w: f64| v.as_vec3().extend(w as f32).to_array();
        [0, 1, 2, 0, 2, 3].map(|k| PolygonCorner {
            position: outline.corners[k].as_vec3().to_array(),
            id: outline.id,
            plane: v4(polygon.normal, polygon.offset),
            edges: polygon.edges.map(|(inward, offset)| v4(inward, offset)),
        })
    }
}

impl From<&Proxy> for ProxyInstance {
    fn from(p: &Proxy) -> ProxyInstance {
        let f3 = |v: crate::geom::DVec3| v.as_vec3().to_array();
        ProxyInstance {
            centre: f3(p.centre),
            axes: p.axes.map(f3),
            lo: f3(p.lo),
            hi: f3(p.hi),
            id: p.id,
        }
    }
}

/// A compiled solid's proxies and the pipelines that draw it into images of
/// one colour format.
pub struct ProxyPipeline {
    /// The three proxy passes (nearest, ring, beyond) for the boxes and for
    /// the polygons, where there are any.
    box_passes: Option<[wgpu::RenderPipeline; 3]>,
    polygon_passes: Option<[wgpu::RenderPipeline; 3]>,
    /// Where the boundary is plane faces only: their polygons shaded.
    forward: Option<wgpu::RenderPipeline>,
    polygon_corners: wgpu::Buffer,
    corner_count: u32,
    resolve: wgpu::RenderPipeline,
    search: wgpu::RenderPipeline,
    nearest_layout: wgpu::BindGroupLayout,
    beyond_layout: wgpu::BindGroupLayout,
    instances: wgpu::Buffer,
    proxies: Vec<Proxy>,
    outlines: Vec<Outline>,
    radius: f64,
    uniforms: wgpu::Buffer,
    camera_group: wgpu::BindGroup,
}

/// The proxy passes' textures for images of one size.
pub struct ProxyTargets {
    size: (u32, u32),
    nearest: wgpu::TextureView,
    beyond: wgpu::TextureView,
    depth: wgpu::TextureView,
    stencil: wgpu::TextureView,
    nearest_group: wgpu::BindGroup,
    beyond_group: wgpu::BindGroup,
}

impl ProxyTargets {
    /// The image size they are for.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }
}

/// Whether a frame runs the proxies, or sends every pixel to the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Route {
    /// The proxies tell each pixel where to search.
    Proxies,
    /// The boundary is plane faces only: their polygons are drawn shaded.
    Forward,
    /// A box holds the eye (its entry is behind the eye), or the options ask
    /// for a section or supersampling: the whole search everywhere.
    Search,
}

impl ProxyPipeline {
    /// Builds the proxies of `compiled` (the exact method) and the pipelines
    /// that draw them, the last into `format`.
    pub fn new(
        gpu: &GpuRenderer,
        compiled: &Compiled,
        format: wgpu::TextureFormat,
    ) -> Result<ProxyPipeline, GpuError> {
        use wgpu::util::DeviceExt;
        let module = compiled.proxy_module().map_err(|d| {
            let messages: Vec<String> = d.0.iter().map(|d| d.message.clone()).collect();
            GpuError::Failed(messages.join("; "))
        })?;
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("tpps proxies"),
            source: wgpu::ShaderSource::Naga(Cow::Owned(module)),
        });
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
        let texture = |sample_type| wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        };
        let camera_layout = layout(&[entry(
            0,
            wgpu::ShaderStages::VERTEX_FRAGMENT,
            wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
        )]);
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let nearest_layout = layout(&[entry(0, fragment, texture(wgpu::TextureSampleType::Uint))]);
        let beyond_layout = layout(&[entry(
            0,
            fragment,
            texture(wgpu::TextureSampleType::Float { filterable: false }),
        )]);
        let pipeline_layout = |groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("tpps proxies"),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x3,
            4 => Float32x3, 5 => Float32x3, 6 => Uint32
        ];
        let corner_attributes = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Uint32, 2 => Float32x4,
            3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
        ];
        // The boxes, one instance each, or the polygons' triangles.
        let box_geometry = (
            "vs_proxy",
            wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<ProxyInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &attributes,
            },
            // The eye is outside every box drawn (else the frame searches):
            // its front faces are where rays enter.
            Some(wgpu::Face::Back),
        );
        let polygon_geometry = (
            "vs_polygon",
            wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<PolygonCorner>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &corner_attributes,
            },
            None,
        );
        let boxes = |geometry: &(&str, wgpu::VertexBufferLayout, Option<wgpu::Face>),
                     layout: &wgpu::PipelineLayout,
                     entry_point,
                     format,
                     write_mask| {
            let (vertex_entry, buffer, cull_mode) = geometry;
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry_point),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vertex_entry),
                    compilation_options: Default::default(),
                    buffers: &[Some(buffer.clone())],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: *cull_mode,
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
                    module: &module,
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
        let first = pipeline_layout(&[Some(&camera_layout)]);
        let filtered = pipeline_layout(&[Some(&camera_layout), Some(&nearest_layout)]);
        // The three proxy passes for one kind of geometry.
        let passes = |geometry| {
            [
                boxes(
                    geometry,
                    &first,
                    "fs_proxy_nearest",
                    NEAREST,
                    wgpu::ColorWrites::ALL,
                ),
                boxes(
                    geometry,
                    &filtered,
                    "fs_proxy_ring",
                    BEYOND,
                    wgpu::ColorWrites::RED,
                ),
                boxes(
                    geometry,
                    &filtered,
                    "fs_proxy_beyond",
                    BEYOND,
                    wgpu::ColorWrites::GREEN,
                ),
            ]
        };
        let radius = compiled.solid.bounds().radius;
        let plan = compiled.solid.plan();
        let proxies = proxy::proxies(plan, radius);
        let polygons = proxy::outlines(plan, radius);
        let box_passes = (!proxies.is_empty()).then(|| passes(&box_geometry));
        let polygon_passes = (!polygons.is_empty()).then(|| passes(&polygon_geometry));
        // Plane faces alone: their polygons shaded where they are nearest.
        let forward = proxies.is_empty().then(|| {
            boxes(
                &polygon_geometry,
                &first,
                "fs_polygon",
                format,
                wgpu::ColorWrites::ALL,
            )
        });
        let all = pipeline_layout(&[
            Some(&camera_layout),
            Some(&nearest_layout),
            Some(&beyond_layout),
        ]);
        // The whole search's module: the compiled solid's own.
        let full = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("tpps solid"),
            source: wgpu::ShaderSource::Naga(Cow::Owned(compiled.naga_module().clone())),
        });
        let full_screen = |layout: &wgpu::PipelineLayout, module, entry_point, compare, pass_op| {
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
                    module,
                    entry_point: Some("vs_main"),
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
                    targets: &[Some(format.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        // The resolve marks what it drew; the search runs where it did not.
        // The two large stages compile at once (a driver compiles on the
        // thread that makes the pipeline), so the first frame comes no later
        // than the full-screen pipeline's.
        let (resolve, search) = std::thread::scope(|scope| {
            // Error scopes are per thread: this one has its own.
            let search = scope.spawn(|| {
                let errors = device.push_error_scope(wgpu::ErrorFilter::Validation);
                let pipeline = full_screen(
                    &first,
                    &full,
                    "fs_main",
                    wgpu::CompareFunction::NotEqual,
                    wgpu::StencilOperation::Keep,
                );
                match pollster::block_on(errors.pop()) {
                    Some(e) => Err(GpuError::Failed(e.to_string())),
                    None => Ok(pipeline),
                }
            });
            let resolve = full_screen(
                &all,
                &module,
                "fs_resolve",
                wgpu::CompareFunction::Always,
                wgpu::StencilOperation::Replace,
            );
            (resolve, search.join())
        });
        let search = search
            .map_err(|_| GpuError::Failed("making the search's pipeline panicked".into()))??;
        let vertices = |contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("tpps proxies"),
                contents,
                usage: wgpu::BufferUsages::VERTEX,
            })
        };
        let data: Vec<ProxyInstance> = proxies.iter().map(ProxyInstance::from).collect();
        let instances = vertices(bytemuck::cast_slice(&data));
        let corners: Vec<PolygonCorner> = polygons.iter().flat_map(PolygonCorner::of).collect();
        let polygon_corners = vertices(bytemuck::cast_slice(&corners));
        let (mut buffers, camera_group) = super::gpu::uniforms(
            device,
            &camera_layout,
            &[std::mem::size_of::<CameraUniform>() as u64],
        );
        let uniforms = buffers.remove(0);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Failed(e.to_string()));
        }
        Ok(ProxyPipeline {
            box_passes,
            polygon_passes,
            forward,
            polygon_corners,
            corner_count: corners.len() as u32,
            resolve,
            search,
            nearest_layout,
            beyond_layout,
            instances,
            proxies,
            outlines: polygons,
            radius,
            uniforms,
            camera_group,
        })
    }

    /// How many boxes it draws.
    pub fn count(&self) -> usize {
        self.proxies.len()
    }

    /// The textures of the proxy passes for images of this size.
    pub fn targets(&self, gpu: &GpuRenderer, (width, height): (u32, u32)) -> ProxyTargets {
        let texture = |format, binding: bool| {
            let usage = match binding {
                true => wgpu::TextureUsages::TEXTURE_BINDING,
                false => wgpu::TextureUsages::empty(),
            };
            super::embed::attachment(&gpu.device, (width, height), format, usage)
                .create_view(&Default::default())
        };
        let (nearest, beyond, depth, stencil) = (
            texture(NEAREST, true),
            texture(BEYOND, true),
            texture(DEPTH, false),
            texture(STENCIL, false),
        );
        let group = |layout, view| {
            gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("tpps proxies"),
                layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(view),
                }],
            })
        };
        ProxyTargets {
            size: (width, height),
            nearest_group: group(&self.nearest_layout, &nearest),
            beyond_group: group(&self.beyond_layout, &beyond),
            nearest,
            beyond,
            depth,
            stencil,
        }
    }

    /// Writes the camera, style and section for the next frame, and says
    /// whether it runs the proxies.
    pub fn set_view(&self, gpu: &GpuRenderer, camera: &Camera, options: &RenderOptions) -> Route {
        let uniform = CameraUniform::new(camera, options);
        gpu.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniform));
        // The near plane clips what lies that close to the eye.
        let margin = proxy::NEAR * self.radius;
        let inside = self.proxies.iter().any(|p| p.holds(camera.eye, margin))
            || self.outlines.iter().any(|o| o.near(camera.eye, margin));
        if inside || options.section.is_some() || options.samples > 1 {
            Route::Search
        } else if self.forward.is_some() {
            Route::Forward
        } else {
            Route::Proxies
        }
    }

    /// Records the proxy passes of a frame into `targets`.
    pub fn draw_proxies(&self, encoder: &mut wgpu::CommandEncoder, targets: &ProxyTargets) {
        let passes = [
            (&targets.nearest, Some(proxy::NONE as f64)),
            (&targets.beyond, Some(0.0)),
            (&targets.beyond, None),
        ];
        for (k, (view, clear)) in passes.into_iter().enumerate() {
            let load = match clear {
                Some(r) => wgpu::LoadOp::Clear(wgpu::Color {
                    r,
                    g: 0.0,
                    b: 0.0,
                    a: 0.0,
                }),
                None => wgpu::LoadOp::Load,
            };
            let mut pass = depth_pass(encoder, (view, load), (&targets.depth, 0.0));
            pass.set_bind_group(0, &self.camera_group, &[]);
            if k > 0 {
                pass.set_bind_group(1, &targets.nearest_group, &[]);
            }
            if let Some(pipelines) = &self.box_passes {
                pass.set_pipeline(&pipelines[k]);
                pass.set_vertex_buffer(0, self.instances.slice(..));
                pass.draw(0..36, 0..self.proxies.len() as u32);
            }
            if let Some(pipelines) = &self.polygon_passes {
                pass.set_pipeline(&pipelines[k]);
                pass.set_vertex_buffer(0, self.polygon_corners.slice(..));
                pass.draw(0..self.corner_count, 0..1);
            }
        }
    }

    /// Records a `Forward` frame into `view`: the polygons, shaded, over
    /// what a miss shows (`miss`, in this frame's shading).
    pub fn draw_forward(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &ProxyTargets,
        view: &wgpu::TextureView,
        miss: wgpu::Color,
    ) {
        let Some(forward) = &self.forward else {
            return;
        };
        let mut pass = depth_pass(
            encoder,
            (view, wgpu::LoadOp::Clear(miss)),
            (&targets.depth, 0.0),
        );
        pass.set_pipeline(forward);
        pass.set_bind_group(0, &self.camera_group, &[]);
        pass.set_vertex_buffer(0, self.polygon_corners.slice(..));
        pass.draw(0..self.corner_count, 0..1);
    }

    /// Records the full-screen passes over rows `rows` of `view` (cleared
    /// first where `clear`): for `Proxies`, after `draw_proxies` into
    /// `targets`, the resolve, then the search where it proved nothing; for
    /// `Search`, the search.
    pub fn draw_resolve(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &ProxyTargets,
        view: &wgpu::TextureView,
        rows: std::ops::Range<u32>,
        (route, clear): (Route, bool),
    ) {
        let (load, stencil) = match clear {
            true => (
                wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                wgpu::LoadOp::Clear(0),
            ),
            false => (wgpu::LoadOp::Load, wgpu::LoadOp::Load),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("tpps resolve"),
            color_attachments: &[Some(super::gpu::stored(view, load))],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.stencil,
                depth_ops: None,
                stencil_ops: Some(wgpu::Operations {
                    load: stencil,
                    store: wgpu::StoreOp::Store,
                }),
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_scissor_rect(0, rows.start, targets.size.0, rows.end - rows.start);
        pass.set_stencil_reference(RESOLVED);
        pass.set_bind_group(0, &self.camera_group, &[]);
        if route == Route::Proxies {
            pass.set_pipeline(&self.resolve);
            pass.set_bind_group(1, &targets.nearest_group, &[]);
            pass.set_bind_group(2, &targets.beyond_group, &[]);
            pass.draw(0..3, 0..1);
        }
        pass.set_pipeline(&self.search);
        pass.draw(0..3, 0..1);
    }

    /// Renders one image as `camera` sees it: the proxy passes in one
    /// submission, the full-screen pass band by band (`BAND_ROWS` rows a
    /// submission, as the full-screen pipeline draws).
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
        let route = self.set_view(gpu, camera, options);
        let view = image.create_view(&Default::default());
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        if route == Route::Forward {
            self.draw_forward(&mut encoder, &targets, &view, miss_color(camera, options));
            gpu.queue.submit([encoder.finish()]);
            progress.advance(height as u64);
            return gpu.read_image(&image);
        }
        if route == Route::Proxies {
            self.draw_proxies(&mut encoder, &targets);
        }
        gpu.queue.submit([encoder.finish()]);
        for band in 0..height.div_ceil(BAND_ROWS) {
            let rows = band * BAND_ROWS..((band + 1) * BAND_ROWS).min(height);
            let count = (rows.end - rows.start) as u64;
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            self.draw_resolve(&mut encoder, &targets, &view, rows, (route, band == 0));
            gpu.queue.submit([encoder.finish()]);
            gpu.wait()?;
            progress.advance(count);
        }
        gpu.read_image(&image)
    }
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
