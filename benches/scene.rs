//! A scene's frame against one solid's covering as many pixels, on one
//! adapter in one run: 100 columns (one shape placed 100 times, drawn in
//! one pass, each within its bounds) and one column as large as covers the
//! same pixels through the same camera, drawn by the single solid's
//! pipelines (proxies, and full-screen); then how long the 50-solid
//! example takes from its text to every shape compiled.
//! Frame times are submit to readback, the median of `FRAMES` frames taken
//! in turn after a warm-up.
//! `cargo bench --bench scene [-- SIZE]` (1024 by default).

use std::time::{Duration, Instant};
use tpps::render::camera::View;
use tpps::render::gpu::GpuRenderer;
use tpps::render::scene::SceneRenderer;
use tpps::render::Draw;
use tpps::render::{Backend, Camera, Image, Pipeline, Progress, RenderOptions, Renderer};

const FRAMES: usize = 5;
/// Columns along each side of the grid.
const GRID: usize = 10;
/// The grid's spacing, in column radii.
const SPACING: f64 = 3.0;

/// The grid of columns as a scene: radius 1, height 4.
fn grid() -> String {
    let mut source = String::from(
        "part column(x, y) {\n    param v in [0, 2*pi]\n    M = (x + u*cos(v), y + u*sin(v), 4*w)\n}\n",
    );
    for i in 0..GRID {
        for j in 0..GRID {
            let (x, y) = (SPACING * i as f64, SPACING * j as f64);
            source += &format!("solid c{i}_{j} = column({x}, {y})\n");
        }
    }
    source
}

/// One column of radius `r` and height 4r standing at `(x, y)`.
fn column(x: f64, y: f64, r: f64) -> String {
    format!(
        "param v in [0, 2*pi]\nM = ({x} + {r}*u*cos(v), {y} + {r}*u*sin(v), {}*w)\n",
        4.0 * r
    )
}

fn compiled(source: &str) -> Vec<(tpps::Compiled, Option<[f64; 3]>)> {
    let scene = tpps::check_scene(source).unwrap();
    scene
        .solids
        .into_iter()
        .map(|named| {
            let checked = tpps::Checked {
                solid: named.solid,
                warnings: Default::default(),
            };
            let compiled = tpps::compile_checked(checked, tpps::Variant::default()).unwrap();
            (compiled, named.color)
        })
        .collect()
}

fn covered(image: &Image) -> usize {
    let background = RenderOptions::default()
        .style
        .background
        .map(tpps::render::to_byte);
    image
        .rgba
        .chunks(4)
        .filter(|p| p[..3] != background)
        .count()
}

fn median(mut times: Vec<Duration>) -> f64 {
    times.sort();
    times[times.len() / 2].as_secs_f64() * 1e3
}

/// Medians of `FRAMES` frames of each render, taken in turn after one
/// warm-up round.
fn interleaved_ms<const N: usize>(renders: [&dyn Fn() -> Duration; N]) -> [f64; N] {
    let mut times: [Vec<Duration>; N] = std::array::from_fn(|_| Vec::new());
    for frame in 0..=FRAMES {
        for (k, render) in renders.iter().enumerate() {
            let time = render();
            if frame > 0 {
                times[k].push(time);
            }
        }
    }
    times.map(median)
}

fn timed(render: impl Fn() -> Image) -> Duration {
    let start = Instant::now();
    render();
    start.elapsed()
}

fn main() {
    let size: u32 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1024);
    let options = RenderOptions::default();
    let hidden = Progress::hidden();
    let scene = compiled(&grid());
    let solids: Vec<&tpps::solid::Solid> = scene.iter().map(|(c, _)| &c.solid).collect();
    let camera: Camera = View::default().camera(&solids, size, size);
    let shapes = tpps::shapes::distinct(&solids).len();
    let drawn = SceneRenderer::new(&scene, Backend::Gpu).unwrap();
    println!(
        "adapter: {}; {size}×{size}, the scene's default camera for both, submit to readback, median of {FRAMES} frames in turn",
        drawn.device()
    );
    let scene_image = drawn.render(&camera, &options, &hidden).unwrap();
    let scene_pixels = covered(&scene_image);
    // The one column at the grid's centre, scaled until it covers as many
    // pixels (coverage grows as the square of its size).
    let centre = SPACING * (GRID - 1) as f64 / 2.0;
    let mut r = 3.0;
    let mut one = compiled(&column(centre, centre, r));
    let gpu = GpuRenderer::new().expect("a GPU adapter");
    for _ in 0..4 {
        let renderer = Renderer::on_gpu(&gpu, &one[0].0).unwrap();
        let pixels = covered(&renderer.render(&camera, &options, &hidden).unwrap());
        r *= (scene_pixels as f64 / pixels as f64).sqrt();
        one = compiled(&column(centre, centre, r));
    }
    let proxies = Renderer::on_gpu_with(&gpu, &one[0].0, Pipeline::Proxies).unwrap();
    let full = Renderer::on_gpu_with(&gpu, &one[0].0, Pipeline::Fullscreen).unwrap();
    let one_pixels = covered(&proxies.render(&camera, &options, &hidden).unwrap());
    let scene_frame = || timed(|| drawn.render(&camera, &options, &hidden).unwrap());
    let proxy_frame = || timed(|| proxies.render(&camera, &options, &hidden).unwrap());
    let full_frame = || timed(|| full.render(&camera, &options, &hidden).unwrap());
    let [ts, tp, tf] = interleaved_ms([&scene_frame, &proxy_frame, &full_frame]);
    println!("| drawn | solids | shapes | pixels covered | ms | scene / this |");
    println!("| --- | ---: | ---: | ---: | ---: | ---: |");
    println!(
        "| the grid, one pass | {} | {shapes} | {scene_pixels} | {ts:.1} | |",
        scene.len()
    );
    println!(
        "| one column (r = {r:.2}), proxies | 1 | 1 | {one_pixels} | {tp:.1} | {:.2}× |",
        ts / tp
    );
    println!(
        "| one column, full-screen | 1 | 1 | {one_pixels} | {tf:.1} | {:.2}× |",
        ts / tf
    );

    // The 50-solid example: text to every solid checked and each shape's
    // template compiled to a validated module (what the GPU draws).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/hall.tpps");
    let text = std::fs::read_to_string(&path).unwrap();
    let prepare = || {
        let start = Instant::now();
        let scene = tpps::check_scene_at(&text, &path).0.unwrap();
        let shapes = scene.shapes();
        for shape in &shapes {
            let checked = tpps::Checked {
                solid: scene.solids[shape.template].solid.clone(),
                warnings: Default::default(),
            };
            tpps::compile_checked(checked, tpps::Variant::default()).unwrap();
        }
        (start.elapsed(), scene.solids.len(), shapes.len())
    };
    prepare();
    let runs: Vec<(Duration, usize, usize)> = (0..FRAMES).map(|_| prepare()).collect();
    let (_, count, shapes) = runs[0];
    let ms = median(runs.iter().map(|r| r.0).collect());
    println!("\nhall.tpps ({count} solids, {shapes} shapes): checked and every shape compiled in {ms:.0} ms (median of {FRAMES})");
}
