//! Frame times of the exact method against the paper's, on one adapter in
//! one run: every example at 1024×1024 (default camera), both methods, the
//! hand-written analytic shader for the tetrahedron, the CPU renderer, and
//! the anchor: the solid's exported mesh (`export --resolution 64`)
//! rasterised by a plain pipeline (submit to readback, `FRAMES` frames).
//! Times are submit-to-readback, the median of `FRAMES` frames after one
//! warm-up frame (for the analytic tetrahedron and the exact one beside
//! it, `INTERLEAVED_FRAMES` frames taken in turn); the CPU renderer's, the
//! median of `FRAMES` frames taken in turn with the exact GPU frame, which
//! its ratio is to.
//! `cargo bench --bench render [-- SIZE] [NAME ...]` (names pick examples;
//! all by default).

mod examples;

use std::time::{Duration, Instant};
use tpps::render::cpu::CpuRenderer;
use tpps::render::embed::{self, EmbeddedView};
use tpps::render::gpu::{GpuRenderer, SolidPipeline, FORMAT};
use tpps::render::proxy::ProxyPipeline;
use tpps::render::Draw;
use tpps::render::{Camera, Image, Progress, RenderOptions, ShadeMode};
use tpps::Method;

const FRAMES: usize = 5;
const INTERLEAVED_FRAMES: usize = 15;

fn median(mut times: Vec<Duration>) -> f64 {
    times.sort();
    times[times.len() / 2].as_secs_f64() * 1e3
}

/// The time of one frame of a GPU pipeline: the GPU's own, from timestamp
/// queries, where the device has them; else submit to readback.
fn gpu_frame_time(gpu: &GpuRenderer, pipeline: &SolidPipeline, camera: &Camera) -> Duration {
    let options = RenderOptions::default();
    gpu.set_view(pipeline, camera, &options);
    if let Some(time) = gpu
        .draw_time(pipeline, camera.width, camera.height)
        .unwrap()
    {
        return time;
    }
    let start = Instant::now();
    gpu.render_with(pipeline, camera, &options, &Progress::hidden())
        .unwrap();
    start.elapsed()
}

fn gpu_ms(gpu: &GpuRenderer, pipeline: &SolidPipeline, camera: &Camera) -> f64 {
    gpu_frame_time(gpu, pipeline, camera);
    median(
        (0..FRAMES)
            .map(|_| gpu_frame_time(gpu, pipeline, camera))
            .collect(),
    )
}

/// Medians of `frames` frames of each renderer (each call renders one and
/// returns its time), taken in turn, so that the machine's drift falls on
/// both alike.
fn interleaved_ms(renders: [&dyn Fn() -> Duration; 2], frames: usize) -> [f64; 2] {
    let mut times = [Vec::new(), Vec::new()];
    for frame in 0..=frames {
        for (k, render) in renders.iter().enumerate() {
            let time = render();
            // The first round warms up.
            if frame > 0 {
                times[k].push(time);
            }
        }
    }
    times.map(median)
}

/// Mean Newton steps per face solve (a closed-form solve counts one step),
/// read from the counts shading.
fn steps_per_solve(image: &Image) -> f64 {
    let (mut steps, mut solves) = (0u64, 0u64);
    for p in image.rgba.chunks(4) {
        steps += p[0] as u64 + 256 * p[1] as u64;
        solves += p[2] as u64;
    }
    steps as f64 / solves.max(1) as f64
}

/// The median time of a frame of the solid's exported mesh (resolution
/// 64) rasterised with depth by a plain pipeline, submit to readback;
/// None where the solid has no mesh.
fn mesh_ms(gpu: &GpuRenderer, compiled: &tpps::Compiled, camera: &Camera) -> Option<f64> {
    use wgpu::util::DeviceExt;
    let (mesh, _) = tpps::mesh::tessellate(&compiled.solid, 64).ok()?;
    let device = &gpu.device;
    // Three corners a triangle, each its position and its normal.
    let vertices: Vec<f32> = mesh
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t.vertices[k], t.normals[k])))
        .flat_map(|(p, n)| {
            let (p, n) = (mesh.positions[p as usize], mesh.normals[n as usize]);
            [p.x, p.y, p.z, n.x, n.y, n.z].map(|c| c as f32)
        })
        .collect();
    let corners = (vertices.len() / 6) as u32;
    let buffer = |contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents,
            usage,
        })
    };
    let vertex_buffer = buffer(bytemuck::cast_slice(&vertices), wgpu::BufferUsages::VERTEX);
    let bounds = compiled.solid.bounds();
    let distance = (camera.eye - bounds.center).length();
    let view = EmbeddedView::of(camera, 0.01 * distance, 100.0 * distance);
    let mut scene = (view.projection * view.view)
        .as_mat4()
        .to_cols_array()
        .to_vec();
    scene.extend([0.48f32, 0.6, 0.64, 0.0]);
    let uniform = buffer(bytemuck::cast_slice(&scene), wgpu::BufferUsages::UNIFORM);
    let depth_format = wgpu::TextureFormat::Depth32Float;
    let buffers = [Some(wgpu::VertexBufferLayout {
        array_stride: 24,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    })];
    let pipeline = embed::scene_pipeline(
        device,
        &naga::front::wgsl::parse_str(include_str!("mesh-raster.wgsl")).unwrap(),
        &buffers,
        FORMAT,
        depth_format,
    );
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    let size = (camera.width, camera.height);
    let color = embed::target(device, size, FORMAT);
    let depth = embed::target(device, size, depth_format);
    let (color_view, depth_view) = (
        color.create_view(&Default::default()),
        depth.create_view(&Default::default()),
    );
    let frame = || {
        let start = Instant::now();
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass =
                embed::scene_pass(&mut encoder, &color_view, &depth_view, wgpu::Color::WHITE);
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.set_vertex_buffer(0, vertex_buffer.slice(..));
            pass.draw(0..corners, 0..1);
        }
        gpu.queue.submit([encoder.finish()]);
        gpu.read_image(&color).unwrap();
        start.elapsed()
    };
    frame();
    Some(median((0..FRAMES).map(|_| frame()).collect()))
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let size: u32 = args.iter().find_map(|a| a.parse().ok()).unwrap_or(1024);
    let names: Vec<&String> = args.iter().filter(|a| a.parse::<u32>().is_err()).collect();
    let gpu = GpuRenderer::new().expect("a GPU adapter");
    println!(
        "adapter: {}; {size}×{size}, default camera, median of {FRAMES} frames after a warm-up; GPU times {}",
        gpu.adapter_name(),
        match gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            true => "from timestamp queries",
            false => "from submit to readback",
        }
    );
    println!("| solid | exact ms | paper ms | paper / exact | exact steps/solve | paper steps/solve | CPU exact ms | CPU / GPU | mesh ms | exact / mesh | proxies ms | full-screen ms | full-screen / proxies | proxies / mesh | proxy triangles |");
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    let counts = RenderOptions {
        shade: ShadeMode::Counts,
        ..RenderOptions::default()
    };
    for path in examples::paths() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if !names.is_empty() && !names.iter().any(|n| **n == name) {
            continue;
        }
        let source = std::fs::read_to_string(&path).unwrap();
        let exact = tpps::compile_with(&source, Method::Exact).unwrap();
        let paper = tpps::compile_with(&source, Method::Paper).unwrap();
        let camera = Camera::default_for(&exact.solid, size, size);
        let pe = gpu
            .pipeline(exact.naga_module(), exact.tree(), FORMAT)
            .unwrap();
        let pp = gpu
            .pipeline(paper.naga_module(), paper.tree(), FORMAT)
            .unwrap();
        let (te, tp) = (gpu_ms(&gpu, &pe, &camera), gpu_ms(&gpu, &pp, &camera));
        let hidden = Progress::hidden();
        let full_screen =
            tpps::render::Renderer::on_gpu_with(&gpu, &exact, tpps::render::Pipeline::Fullscreen)
                .unwrap();
        let se = steps_per_solve(&full_screen.render(&camera, &counts, &hidden).unwrap());
        let sp = steps_per_solve(&gpu.render(&paper, &camera, &counts, &hidden).unwrap());
        let cpu = CpuRenderer::new(&exact.solid);
        let cpu_frame = || {
            let start = Instant::now();
            cpu.render(&camera, &RenderOptions::default(), &hidden);
            start.elapsed()
        };
        let gpu_frame = || gpu_frame_time(&gpu, &pe, &camera);
        let [tg, tc] = interleaved_ms([&gpu_frame, &cpu_frame], FRAMES);
        // The proxy pipeline beside the full-screen one, both submit to
        // readback, in turn.
        let proxies = ProxyPipeline::new(&gpu, &exact, FORMAT).unwrap();
        let options = RenderOptions::default();
        let proxy_frame = || {
            let start = Instant::now();
            proxies.render(&gpu, &camera, &options, &hidden).unwrap();
            start.elapsed()
        };
        let full_frame = || {
            let start = Instant::now();
            gpu.render_with(&pe, &camera, &options, &hidden).unwrap();
            start.elapsed()
        };
        let [tx, tf] = interleaved_ms([&proxy_frame, &full_frame], FRAMES);
        // A folded solid has no mesh (its faces do not bound it).
        let (mesh, ratio, proxy_ratio) = match mesh_ms(&gpu, &exact, &camera) {
            Some(tm) => (
                format!("{tm:.2}"),
                format!("{:.1}×", te / tm),
                format!("{:.1}×", tx / tm),
            ),
            None => ("—".to_string(), "—".to_string(), "—".to_string()),
        };
        println!(
            "| {name} | {te:.1} | {tp:.1} | {:.1}× | {se:.2} | {sp:.2} | {tc:.1} | {:.2}× | {mesh} | {ratio} | {tx:.1} | {tf:.1} | {:.1}× | {proxy_ratio} | {} |",
            tp / te,
            tc / tg,
            tf / tx,
            proxies.triangles(),
        );
        if name == "tetrahedron" {
            let analytic =
                naga::front::wgsl::parse_str(include_str!("analytic-tetrahedron.wgsl")).unwrap();
            let pa = gpu.pipeline(&analytic, &[], FORMAT).unwrap();
            // Frames of a few ms each: alternate the two shaders over many
            // frames, so the machine's drift falls on both alike.
            let exact_frame = || gpu_frame_time(&gpu, &pe, &camera);
            let analytic_frame = || gpu_frame_time(&gpu, &pa, &camera);
            let renders: [&dyn Fn() -> Duration; 2] = [&exact_frame, &analytic_frame];
            let [te, ta] = interleaved_ms(renders, INTERLEAVED_FRAMES);
            // The proxies against it alike, submit to readback.
            let analytic_frame = || {
                let start = Instant::now();
                gpu.render_with(&pa, &camera, &options, &hidden).unwrap();
                start.elapsed()
            };
            let renders: [&dyn Fn() -> Duration; 2] = [&proxy_frame, &analytic_frame];
            let [tx, tb] = interleaved_ms(renders, INTERLEAVED_FRAMES);
            println!(
                "| tetrahedron, analytic shader | {ta:.1} | | exact / analytic {:.2}× (exact {te:.1} ms, alternating); proxies / analytic {:.2}× ({tx:.1} against {tb:.1} ms, submit to readback, alternating) | | | | |",
                te / ta,
                tx / tb
            );
        }
    }
}
