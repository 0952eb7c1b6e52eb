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
//! FILE defaults to `examples/torus-sector.tpps`, and the grid lies across
//! the middle of the solid's height. With `-o` the picture is written
//! there (800×600); without, it opens in a window (Esc or Q closes it).

use std::error::Error;
use std::sync::Arc;
use tpps::render::camera::View;
use tpps::render::embed::{self, EmbeddedSolid, EmbeddedView};
use tpps::render::gpu::GpuRenderer;
use tpps::render::RenderOptions;
use tpps::Compiled;
use wgpu::util::DeviceExt;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// The picture's size.
const WIDTH: u32 = 800;
const HEIGHT: u32 = 600;
/// The picture's format off screen (the shader applies gamma itself).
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

/// The scene: the solid and this program's grid, ready to draw into any
/// target of one colour format.
struct Scene {
    compiled: Compiled,
    solid: EmbeddedSolid,
    grid: wgpu::RenderPipeline,
    grid_uniform: wgpu::Buffer,
    grid_group: wgpu::BindGroup,
}

impl Scene {
    fn new(
        gpu: &GpuRenderer,
        compiled: Compiled,
        color: wgpu::TextureFormat,
    ) -> Result<Scene, Box<dyn Error>> {
        let device = &gpu.device;
        let solid = EmbeddedSolid::new(device, &compiled, color, DEPTH)?;
        let grid = embed::scene_pipeline(
            device,
            &naga::front::wgsl::parse_str(GRID_SHADER)?,
            &[],
            color,
            DEPTH,
        );
        // clip (16 floats) and size (4).
        let grid_uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("grid"),
            contents: bytemuck::cast_slice(&[0.0f32; 20]),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let grid_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("grid"),
            layout: &grid.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: grid_uniform.as_entire_binding(),
            }],
        });
        Ok(Scene {
            compiled,
            solid,
            grid,
            grid_uniform,
            grid_group,
        })
    }

    /// Draws the scene into `target` (`width`×`height`): the grid, then
    /// the solid into the same pass, against the same depth.
    fn draw(&self, gpu: &GpuRenderer, target: &wgpu::TextureView, width: u32, height: u32) {
        let device = &gpu.device;
        // The solid's default view, as `tpps render` frames it.
        let camera = View::default().camera(&[&self.compiled.solid], width, height);
        let bounds = self.compiled.solid.bounds();
        let distance = (camera.eye - bounds.center).length();
        let view = EmbeddedView::of(&camera, 0.01 * distance, 100.0 * distance);
        self.solid
            .set_view(&gpu.queue, &view, &RenderOptions::default());
        // The grid twice the solid's size, across the middle of its height.
        let half = 2.0 * (bounds.max - bounds.min).truncate().max_element() as f32;
        let mut uniform = (view.projection * view.view)
            .as_mat4()
            .to_cols_array()
            .to_vec();
        uniform.extend([half, bounds.center.z as f32, half / 8.0, 0.0]);
        gpu.queue
            .write_buffer(&self.grid_uniform, 0, bytemuck::cast_slice(&uniform));
        let depth = embed::target(device, (width, height), DEPTH);
        let depth_view = depth.create_view(&Default::default());
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let clear = wgpu::Color {
                r: 0.95,
                g: 0.95,
                b: 0.97,
                a: 1.0,
            };
            let mut pass = embed::scene_pass(&mut encoder, target, &depth_view, clear);
            pass.set_pipeline(&self.grid);
            pass.set_bind_group(0, &self.grid_group, &[]);
            pass.draw(0..6, 0..1);
            self.solid.draw(&mut pass);
        }
        gpu.queue.submit([encoder.finish()]);
    }
}

/// The window: the scene drawn again whenever the window asks.
struct Windowed {
    compiled: Option<Compiled>,
    state: Option<(
        Arc<Window>,
        wgpu::Surface<'static>,
        wgpu::SurfaceConfiguration,
        GpuRenderer,
        Scene,
    )>,
    error: Option<String>,
}

impl Windowed {
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), Box<dyn Error>> {
        let attributes = Window::default_attributes()
            .with_title("tpps: a solid in a scene")
            .with_inner_size(winit::dpi::PhysicalSize::new(WIDTH, HEIGHT));
        let window = Arc::new(event_loop.create_window(attributes)?);
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let surface = instance.create_surface(window.clone())?;
        let gpu = GpuRenderer::with_instance(&instance, Some(&surface))?;
        let config = tpps::render::window::surface_config(&surface, &gpu, window.inner_size())?;
        let format = config.format;
        surface.configure(&gpu.device, &config);
        let compiled = self.compiled.take().ok_or("opened twice")?;
        let scene = Scene::new(&gpu, compiled, format)?;
        window.request_redraw();
        self.state = Some((window, surface, config, gpu, scene));
        Ok(())
    }
}

impl ApplicationHandler for Windowed {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_none() {
            if let Err(e) = self.open(event_loop) {
                self.error = Some(e.to_string());
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some((window, surface, config, gpu, scene)) = &mut self.state else {
            return;
        };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key,
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } if logical_key == Key::Named(NamedKey::Escape)
                || logical_key == Key::Character("q".into()) =>
            {
                event_loop.exit()
            }
            WindowEvent::Resized(size) => {
                config.width = size.width.max(1);
                config.height = size.height.max(1);
                surface.configure(&gpu.device, config);
                window.request_redraw();
            }
            WindowEvent::RedrawRequested => match surface.get_current_texture() {
                wgpu::CurrentSurfaceTexture::Success(frame)
                | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => {
                    let view = frame.texture.create_view(&Default::default());
                    scene.draw(gpu, &view, config.width, config.height);
                    window.pre_present_notify();
                    gpu.queue.present(frame);
                }
                _ => {
                    surface.configure(&gpu.device, config);
                    window.request_redraw();
                }
            },
            _ => {}
        }
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut file = "examples/torus-sector.tpps".to_string();
    let mut output = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "-o" | "--output" => output = Some(args.next().ok_or("-o needs a file")?),
            _ => file = arg,
        }
    }
    let source =
        std::fs::read_to_string(&file).map_err(|e| format!("cannot read `{file}`: {e}"))?;
    let compiled = tpps::compile(&source).map_err(|d| d.render(&file, &source, false))?;
    let Some(output) = output else {
        let mut app = Windowed {
            compiled: Some(compiled),
            state: None,
            error: None,
        };
        let event_loop = EventLoop::new().map_err(|e| {
            format!("no window can open ({e}): give -o out.png to write the picture")
        })?;
        event_loop.run_app(&mut app)?;
        return match app.error {
            Some(e) => Err(e.into()),
            None => Ok(()),
        };
    };
    let gpu = GpuRenderer::new()?;
    let scene = Scene::new(&gpu, compiled, COLOR)?;
    let color = embed::target(&gpu.device, (WIDTH, HEIGHT), COLOR);
    scene.draw(&gpu, &color.create_view(&Default::default()), WIDTH, HEIGHT);
    gpu.read_image(&color)?
        .save_png(std::path::Path::new(&output))?;
    eprintln!(
        "{output}: {file} and a ground grid, {WIDTH}×{HEIGHT}, on {}",
        gpu.adapter_name()
    );
    Ok(())
}
