//! The proxy pipeline (the default on the GPU) against the full-screen one:
//! the same solid in every pixel, the same distances, and where the proxies
//! cannot run (the eye inside a box, a section, supersampling) the same
//! bytes.

use crate::common;
use tpps::geom::DVec3;
use tpps::render::camera::View;
use tpps::render::Draw;
use tpps::render::{Camera, Image, Pipeline, Progress, RenderOptions, Renderer};
use tpps::Method;

use common::{compiled as compile, gpu};

const VIEWS: [(f64, f64); 4] = [(45.0, 60.0), (160.0, 75.0), (250.0, 40.0), (330.0, 110.0)];

fn renderers(compiled: &tpps::Compiled) -> [Renderer; 2] {
    [Pipeline::Proxies, Pipeline::Fullscreen]
        .map(|p| Renderer::on_gpu_with(gpu(), compiled, p).unwrap())
}

fn render(renderer: &Renderer, camera: &Camera, options: &RenderOptions) -> Image {
    renderer
        .render(camera, options, &Progress::hidden())
        .unwrap()
}

/// Every example from four sides: the same pixels hit, and each at the
/// full-screen search's distance (within 1e-3 of the bounding radius) but
/// for rays that graze the silhouette, where each search may find the other
/// of two roots (at most 1% of the pixels, each beside a miss; the proxies
/// find the nearer one more often: a cell's own search starts closer).
/// The proxies' shells run Newton from their seeds, not the certified
/// search: a ray that passes a silhouette within Newton's tolerance (1e-5
/// of the radius) may be a hit for them and a miss, rightly, for the
/// certified search. Such a pixel is allowed only beside a miss, at most
/// 0.2% of the hits, and where the CPU's f64 certified search (the oracle)
/// sides with the full-screen one.
#[test]
fn proxies_draw_what_the_full_screen_search_draws() {
    for (name, source) in common::examples() {
        let compiled = compile(&name, &source, Method::Exact);
        let [proxies, full] = renderers(&compiled);
        let oracle = Renderer::new(&compiled, tpps::render::Backend::Cpu).unwrap();
        let radius = compiled.solid.bounds().radius as f32;
        for (theta, phi) in VIEWS {
            let view = View {
                theta_deg: Some(theta),
                phi_deg: phi,
                ..View::default()
            };
            let (width, height) = (96, 72);
            let camera = view.camera(&[&compiled.solid], width, height);
            let options = RenderOptions::default();
            let [p, f] = [&proxies, &full].map(|r| r.depth(&camera, &options).unwrap());
            let miss = |x: i64, y: i64| {
                let inside = (0..width as i64).contains(&x) && (0..height as i64).contains(&y);
                !inside || !f.at(x as u32, y as u32).is_finite()
            };
            let silhouette = |x: i64, y: i64| {
                (-1..=1)
                    .flat_map(|dy| (-1..=1).map(move |dx| (x + dx, y + dy)))
                    .any(|(x, y)| miss(x, y))
            };
            let truth = oracle.depth(&camera, &options).unwrap();
            let (mut hits, mut apart, mut grazed) = (0, 0, 0);
            for y in 0..height {
                for x in 0..width {
                    let (a, b) = (p.at(x, y), f.at(x, y));
                    let here = format!("{name} θ={theta} φ={phi} ({x}, {y})");
                    if a.is_finite() != b.is_finite() {
                        let sided = truth.at(x, y).is_finite() == b.is_finite();
                        let beside = silhouette(x as i64, y as i64);
                        assert!(sided && beside, "{here}: hit by one only");
                        grazed += 1;
                        continue;
                    }
                    if !a.is_finite() {
                        continue;
                    }
                    hits += 1;
                    if (a - b).abs() > 1e-3 * radius {
                        apart += 1;
                        let beside = silhouette(x as i64, y as i64);
                        assert!(beside, "{here}: at {a}, not {b}, off the silhouette");
                    }
                }
            }
            assert!(hits > 200, "{name} θ={theta} φ={phi}: {hits} pixels hit");
            assert!(
                grazed as f64 <= 0.002 * hits as f64,
                "{name} θ={theta} φ={phi}: {grazed} of {hits} pixels hit by one only"
            );
            assert!(
                apart as f64 <= 0.01 * hits as f64,
                "{name} θ={theta} φ={phi}: {apart} of {hits} pixels apart"
            );
        }
    }
}

/// Where the eye is inside a proxy (on a face, in its shell), with a section and with
/// supersampling, every pixel runs the whole search: byte for byte the
/// full-screen pipeline's picture.
#[test]
fn proxies_fall_back_to_the_whole_search() {
    let source = std::fs::read_to_string(common::root().join("examples/cylinder.tpps")).unwrap();
    let plain = compile("cylinder", &source, Method::Exact);
    let sectioned =
        tpps::compile_variant(&source, tpps::Variant::new(Method::Exact, true).unwrap())
            .unwrap_or_else(|_| panic!("cylinder compiles with sections"));
    let default = View::default().camera(&[&plain.solid], 64, 48);
    // On the curved face (inside its shell), looking at the solid's centre.
    let bounds = plain.solid.bounds();
    let side = plain
        .plan()
        .surfaces
        .iter()
        .find(|s| s.kind == tpps::plan::FaceKind::Curved)
        .unwrap();
    let [a, b] = side.map.ranges.map(|r| r.lerp(0.5));
    let inside = View {
        eye: Some(side.point(a, b, &mut Vec::new())),
        target: Some(bounds.center),
        ..View::default()
    };
    let near = inside.camera(&[&plain.solid], 64, 48);
    let section = tpps::render::section::Plane {
        normal: DVec3::X,
        offset: bounds.center.x,
    };
    let cases = [
        (&plain, near, RenderOptions::default()),
        (
            &plain,
            default,
            RenderOptions {
                samples: 2,
                ..RenderOptions::default()
            },
        ),
        (
            &sectioned,
            default,
            RenderOptions {
                section: Some(section),
                ..RenderOptions::default()
            },
        ),
    ];
    for (k, (compiled, camera, options)) in cases.into_iter().enumerate() {
        let [proxies, full] = renderers(compiled);
        let image = render(&proxies, &camera, &options);
        assert_eq!(image, render(&full, &camera, &options), "case {k}");
        let background = options.style.background.map(tpps::render::to_byte);
        let hits = image
            .rgba
            .chunks(4)
            .filter(|p| p[..3] != background)
            .count();
        assert!(hits > 100, "case {k}: {hits} pixels show the solid");
    }
}

/// The cone's apex is a singular point, where a shell fragment's Newton
/// may prove nothing: such fragments mark their tiles, a few, and the
/// search over those tiles draws there what the full-screen search draws
/// (no pixel is left with a mark's bytes, 0 in every channel; the hit
/// masks the same but for a few rays that graze the rim, which each search
/// may take within the edge tolerance or not).
#[test]
fn the_search_draws_the_marked_tiles() {
    use tpps::render::gpu::FORMAT;
    use tpps::render::proxy::{Making, ProxyPipeline, Route};
    let source = std::fs::read_to_string(common::root().join("examples/cone.tpps")).unwrap();
    let compiled = compile("cone", &source, Method::Exact);
    let gpu = gpu();
    let proxies = ProxyPipeline::new(gpu, &compiled, FORMAT).unwrap();
    let size = (1024, 1024);
    let camera = View::default().camera(&[&compiled.solid], size.0, size.1);
    let options = RenderOptions::default();
    let targets = proxies.targets(gpu, size);
    let image = tpps::render::embed::target(&gpu.device, size, FORMAT);
    let route = proxies.set_view(gpu, &camera, &options, Making::Wait);
    assert_eq!(route, Route::Proxies);
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    let view = image.create_view(&Default::default());
    proxies.draw(&mut encoder, &targets, &view, (&camera, &options), route);
    gpu.queue.submit([encoder.finish()]);
    let drawn = gpu.read_image(&image).unwrap();
    let marked = targets.marked_tiles(gpu).unwrap();
    let tiles = size.0.div_ceil(tpps::plan::proxy::MARK_TILE).pow(2) as usize;
    assert!(
        marked > 0 && marked * 50 < tiles,
        "{marked} of {tiles} tiles marked"
    );
    assert!(drawn.rgba.chunks(4).all(|p| p != [0; 4]), "a mark left");
    let [_, full] = renderers(&compiled);
    let reference = render(&full, &camera, &options);
    let background = options.style.background.map(tpps::render::to_byte);
    let shown = |image: &Image| -> Vec<bool> {
        image.rgba.chunks(4).map(|p| p[..3] != background).collect()
    };
    let (a, b) = (shown(&drawn), shown(&reference));
    let width = size.0 as usize;
    let silhouette = |k: usize| {
        let (x, y) = (k % width, k / width);
        let height = b.len() / width;
        let around = [
            ((x + 1).min(width - 1), y),
            (x.saturating_sub(1), y),
            (x, (y + 1).min(height - 1)),
            (x, y.saturating_sub(1)),
        ];
        around.iter().any(|&(x, y)| b[y * width + x])
            && around.iter().any(|&(x, y)| !b[y * width + x])
    };
    let apart: Vec<(usize, usize)> = (0..a.len())
        .filter(|&k| a[k] != b[k])
        .map(|k| (k % width, k / width))
        .collect();
    assert!(
        apart.len() <= 8 && apart.iter().all(|&(x, y)| silhouette(y * width + x)),
        "hit by one search only: {apart:?}"
    );
}

/// A flat face seen from above (the cylinder sector's top cap, z = 3, not
/// affine in its parameters): its proxies' distance is where the ray
/// meets the plane, to f32 rounding, as in the whole search. Newton's own
/// t, off by up to its tolerance over the grazing angle, tied with the
/// outer wall at the rim (one pixel of `cargo bench --bench accuracy`).
#[test]
fn a_flat_face_is_drawn_at_its_plane() {
    let source =
        std::fs::read_to_string(common::root().join("examples/cylinder-sector.tpps")).unwrap();
    let compiled = compile("cylinder-sector", &source, Method::Exact);
    let [proxies, _] = renderers(&compiled);
    let view = View {
        theta_deg: Some(200.0),
        phi_deg: 35.0,
        ..View::default()
    };
    let camera = view.camera(&[&compiled.solid], 96, 72);
    let drawn = proxies.depth(&camera, &RenderOptions::default()).unwrap();
    let frame = camera.frame();
    let (mut on_cap, mut worst) = (0, 0.0f64);
    for y in 0..72 {
        for x in 0..96 {
            let dir = camera.direction(&frame, x as f64 + 0.5, y as f64 + 0.5);
            let t = (3.0 - camera.eye.z) / dir.z;
            let p = camera.eye + dir * t;
            let r = p.truncate().length();
            if !(1.05..1.95).contains(&r) || p.y < 0.05 {
                continue;
            }
            on_cap += 1;
            worst = worst.max((drawn.at(x, y) as f64 - t).abs() / t);
        }
    }
    assert!(on_cap > 300, "{on_cap} pixels on the cap");
    assert!(worst < 1e-6, "a cap pixel {worst:e} of its distance off");
}

/// A frame in a shading mode whose proxy pass is not made yet: an
/// interactive one is drawn by the whole search at once while a thread
/// makes the pass; a still waits for that thread; the pass is then made
/// for every frame after.
#[test]
fn a_new_shading_mode_is_made_beside_the_frames() {
    use tpps::render::proxy::{Making, ProxyPipeline, Route};
    use tpps::render::ShadeMode;
    let source = std::fs::read_to_string(common::root().join("examples/ball.tpps")).unwrap();
    let compiled = compile("ball", &source, Method::Exact);
    let gpu = gpu();
    let proxies = ProxyPipeline::new(gpu, &compiled, tpps::render::gpu::FORMAT).unwrap();
    let camera = View::default().camera(&[&compiled.solid], 64, 64);
    let normals = RenderOptions {
        shade: ShadeMode::Normals,
        ..RenderOptions::default()
    };
    let route = |making| proxies.set_view(gpu, &camera, &normals, making);
    assert_eq!(route(Making::Meanwhile), Route::Search);
    assert_eq!(route(Making::Wait), Route::Proxies);
    assert_eq!(route(Making::Meanwhile), Route::Proxies);
    let default = RenderOptions::default();
    let lambert = proxies.set_view(gpu, &camera, &default, Making::Meanwhile);
    assert_eq!(
        lambert,
        Route::Proxies,
        "the default mode's pass is made with the pipeline"
    );
}

/// A proxy build for a drawing that is gone (a file reloaded while its
/// proxies were built on a thread) stops at the first pipeline it would
/// make after, and says so.
#[test]
fn a_build_no_longer_wanted_stops() {
    use tpps::render::gpu::{GpuError, FORMAT};
    use tpps::render::proxy::ProxyPipeline;
    let source = std::fs::read_to_string(common::root().join("examples/cone.tpps")).unwrap();
    let compiled = compile("cone", &source, Method::Exact);
    let asked = std::cell::Cell::new(0);
    let wanted = || {
        asked.set(asked.get() + 1);
        false
    };
    let built = ProxyPipeline::new_while(gpu(), &compiled, FORMAT, &wanted);
    assert!(matches!(built, Err(GpuError::Abandoned)), "built anyway");
    assert_eq!(asked.get(), 1, "asked again after the answer");
}

/// A torus whose core circle waves in and out (eight times around): its
/// inner side is a saddle, where a ray that grazes the tube may cross it
/// though Newton from a fragment came no nearer than where the tube turns
/// edge-on. The proxies proved such rays misses and left a hole there;
/// they now leave them to the search: every pixel the full-screen search
/// hits, the proxies hit.
#[test]
fn a_saddle_keeps_its_grazing_hits() {
    let source = "param v in [0, 2*pi]\nparam w in [0, 2*pi]\nR = 2 + 0.3*sin(8*v)\nr = 0.5*u\nM = ((R + r*cos(w))*cos(v), (R + r*cos(w))*sin(v), r*sin(w))\n";
    let compiled = compile("wavy torus", source, Method::Exact);
    let [proxies, full] = renderers(&compiled);
    let camera = View::default().camera(&[&compiled.solid], 200, 150);
    let options = RenderOptions::default();
    let [p, f] = [&proxies, &full].map(|r| r.depth(&camera, &options).unwrap());
    let holes: Vec<(u32, u32)> = (0..150)
        .flat_map(|y| (0..200).map(move |x| (x, y)))
        .filter(|&(x, y)| f.at(x, y).is_finite() && !p.at(x, y).is_finite())
        .collect();
    assert!(holes.is_empty(), "holes at {holes:?}");
}
