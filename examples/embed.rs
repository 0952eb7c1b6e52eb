//! A tpps solid inside someone else's scene: a ground grid, rasterised by
//! this program's own pipeline, cuts through the solid, and one render
//! pass with one depth attachment draws both. The solid comes from
//! `tpps::render::embed`, which writes each pixel's exact depth, so the
//! depth test hides the grid behind the solid and the solid below the grid.
//!
//! ```text
//! cargo run --release --example embed -- [FILE.tpps] [-o out.png]
//! ```
//!
//! FILE defaults to `examples/torus-sector.tpps`, the grid lies across the
//! middle of the solid's height, and the picture goes to `embed.png`.

use std::borrow::Cow;
use std::error::Error;
use tpps::render::camera::View;
use tpps::render::embed::{EmbeddedSolid, EmbeddedView};
use tpps::render::gpu::GpuRenderer;
use tpps::render::RenderOptions;
use wgpu::util::DeviceExt;

/// The picture's size.
const WIDTH: u32 = 800;
const HEIGHT: u32 = 600;
const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The grid: a square of side 2 × `half` at height `z`, lines every
/// `spacing`, drawn by `clip` (the same view and projection as the solid's).
const GRID_SHADER: &str = "
struct Grid {
    clip: mat4x4<f32>,
    // x: half the square's side; y: its height; z: the lines' spacing.
    size: vec4<f32>,
}
@group(0) @binding(0) var<uniform> grid: Grid;

struct Vertex {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec2<f32>,
}

@vertex
fn vs(@builtin(vertex_index) i: u32) -> Vertex {
    let corners = array<vec2<f32>, 6>(vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
                                      vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0));
    let xy = corners[i] * grid.size.x;
    return Vertex(grid.clip * vec4<f32>(xy, grid.size.y, 1.0), xy);
}

@fragment
fn fs(v: Vertex) -> @location(0) vec4<f32> {
    let cell = abs(fract(v.world / grid.size.z + 0.5) - 0.5) * grid.size.z;
    let width = 1.5 * fwidth(v.world);
    let line = any(cell < width);
    return select(vec4<f32>(0.78, 0.82, 0.86, 1.0), vec4<f32>(0.25, 0.30, 0.38, 1.0), line);
}
";

fn main() -> Result<(), Box<dyn Error>> {
    let mut file = "examples/torus-sector.tpps".to_string();
    let mut output = "embed.png".to_string();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "-o" | "--output" => output = args.next().ok_or("-o needs a file")?,
            _ => file = arg,
        }
    }
    let source =
        std::fs::read_to_string(&file).map_err(|e| format!("cannot read `{file}`: {e}"))?;
    let compiled = tpps::compile(&source).map_err(|d| d.render(&file, &source, false))?;
    let gpu = GpuRenderer::new()?;
    let device = &gpu.device;

    // The solid's default view, as `tpps render` frames it.
    let camera = View::default().camera(&compiled.solid, WIDTH, HEIGHT);
    let bounds = compiled.solid.bounds();
    let distance = (camera.eye - bounds.center).length();
    let view = EmbeddedView::of(&camera, 0.01 * distance, 100.0 * distance);
    let solid = EmbeddedSolid::new(device, &compiled, COLOR, DEPTH)?;
    solid.set_view(&gpu.queue, &view, &RenderOptions::default());

    // This program's own geometry: the grid, twice the solid's size.
    let half = 2.0 * (bounds.max - bounds.min).truncate().max_element() as f32;
    let size = [half, bounds.center.z as f32, half / 8.0, 0.0];
    let mut uniform: Vec<f32> = (view.projection * view.view)
        .as_mat4()
        .to_cols_array()
        .to_vec();
    uniform.extend(size);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("grid"),
        source: wgpu::ShaderSource::Naga(Cow::Owned(naga::front::wgsl::parse_str(GRID_SHADER)?)),
    });
    let grid = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("grid"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(COLOR.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("grid"),
        contents: bytemuck::cast_slice(&uniform),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let grid_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("grid"),
        layout: &grid.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });

    let target = |format, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d {
                width: WIDTH,
                height: HEIGHT,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let color = target(
        COLOR,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let depth = target(DEPTH, wgpu::TextureUsages::RENDER_ATTACHMENT);
    let (color_view, depth_view) = (
        color.create_view(&Default::default()),
        depth.create_view(&Default::default()),
    );
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: 0.95,
                        g: 0.95,
                        b: 0.97,
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&grid);
        pass.set_bind_group(0, &grid_group, &[]);
        pass.draw(0..6, 0..1);
        // The solid, into the same pass, against the same depth.
        solid.draw(&mut pass);
    }
    gpu.queue.submit([encoder.finish()]);
    gpu.read_image(&color)?
        .save_png(std::path::Path::new(&output))?;
    eprintln!(
        "{output}: {file} and a ground grid, {WIDTH}×{HEIGHT}, on {}",
        gpu.adapter_name()
    );
    Ok(())
}
