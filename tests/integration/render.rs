//! The renderers: the camera formula, GPU against the CPU oracle on every
//! example from several viewpoints, and reference pictures.

use crate::common;
use tpps::render::Draw;

use tpps::geom::DVec3;
use tpps::render::camera::View;
use tpps::render::cpu::CpuRenderer;
use tpps::render::{Camera, Image, Progress, RenderOptions, ShadeMode};
use tpps::Method;

use common::{compiled as compile, gpu};

fn background(options: &RenderOptions) -> [u8; 3] {
    options.style.background.map(tpps::render::to_byte)
}

/// Colours of a pixel both images show the solid in may differ this much.
const COLOR_TOLERANCE: u8 = 4;

/// Pixels where one image shows the solid and the other the background, and
/// pixels where both show it in colours more than `COLOR_TOLERANCE` apart.
fn compare(a: &Image, b: &Image, bg: [u8; 3]) -> (usize, usize) {
    let mut mask_differs = 0;
    let mut color_differs = 0;
    for (pa, pb) in a.rgba.chunks(4).zip(b.rgba.chunks(4)) {
        let (ha, hb) = (pa[..3] != bg, pb[..3] != bg);
        if ha != hb {
            mask_differs += 1;
        } else if ha && (0..3).any(|k| pa[k].abs_diff(pb[k]) > COLOR_TOLERANCE) {
            color_differs += 1;
        }
    }
    (mask_differs, color_differs)
}

const VIEWS: [(f64, f64); 4] = [(45.0, 60.0), (160.0, 75.0), (250.0, 40.0), (330.0, 110.0)];

#[test]
fn gpu_agrees_with_cpu_on_every_example() {
    let gpu = gpu();
    let options = RenderOptions::default();
    for (name, source) in common::examples() {
        let compiled = compile(&name, &source, Method::Exact);
        let cpu = CpuRenderer::new(&compiled.solid);
        // The same search as the CPU's (the proxies' default is held to
        // the full-screen one in `proxies`).
        let full_screen =
            tpps::render::Renderer::on_gpu_with(gpu, &compiled, tpps::render::Pipeline::Fullscreen)
                .unwrap();
        for (theta, phi) in VIEWS {
            let view = View {
                theta_deg: Some(theta),
                phi_deg: phi,
                ..View::default()
            };
            let camera = view.camera(&[&compiled.solid], 96, 72);
            let on_gpu = full_screen
                .render(&camera, &options, &Progress::hidden())
                .unwrap();
            let on_cpu = cpu.render(&camera, &options, &Progress::hidden());
            let (mask, worst) = compare(&on_gpu, &on_cpu, background(&options));
            let hits = on_cpu
                .rgba
                .chunks(4)
                .filter(|p| p[..3] != background(&options))
                .count();
            assert!(
                hits > 200,
                "{name} θ={theta} φ={phi}: the solid is in view ({hits} pixels)"
            );
            // At most 0.1% of the pixels, and those on the silhouette only.
            assert!(
                mask as f64 <= 0.001 * (96.0 * 72.0),
                "{name} θ={theta} φ={phi}: {mask} pixels differ in coverage"
            );
            assert!(
                worst <= 4,
                "{name} θ={theta} φ={phi}: colours differ by {worst}/255"
            );
        }
    }
}

/// A point projects to the pixel the camera formula says, and the GPU draws
/// a small solid around it there (not mirrored).
#[test]
fn camera_projects_to_the_formula_pixel() {
    let camera = Camera {
        eye: DVec3::new(0.0, 0.0, 5.0),
        target: DVec3::ZERO,
        up: DVec3::Y,
        focal: 1.0,
        width: 100,
        height: 80,
    };
    // x = 1/5, y = 0.5/5: column 0.2·80 + 50 = 66, row 40 − 0.1·80 = 32.
    let (px, py) = camera.project(DVec3::new(1.0, 0.5, 0.0)).unwrap();
    assert!(
        (px - 66.0).abs() < 1e-9 && (py - 32.0).abs() < 1e-9,
        "({px}, {py})"
    );
    // The ray through that position passes through the point.
    let frame = camera.frame();
    let d = camera.direction(&frame, px, py);
    let s = 5.0 / -d[2];
    assert!((d[0] * s - 1.0).abs() < 1e-12 && (d[1] * s - 0.5).abs() < 1e-12);

    // A small box centred on (1, 0.5, 0) covers pixel (66, 32) only.
    let source = "c = 0.06
        M = (1 + c*(2*u - 1), 0.5 + c*(2*v - 1), c*(2*w - 1))";
    let compiled = compile("box", source, Method::Exact);
    let image = gpu()
        .render(
            &compiled,
            &camera,
            &RenderOptions::default(),
            &Progress::hidden(),
        )
        .unwrap();
    let bg = background(&RenderOptions::default());
    assert_ne!(
        image.pixel(65, 31)[..3],
        bg,
        "the box covers the pixel whose centre is (65.5, 31.5)"
    );
    assert_eq!(image.pixel(100 - 66, 31)[..3], bg, "no mirror image");
    assert_eq!(image.pixel(65, 80 - 32)[..3], bg, "not upside down");
    let covered = image.rgba.chunks(4).filter(|p| p[..3] != bg).count();
    assert!(
        covered <= 9,
        "the box is about one pixel wide, covered {covered}"
    );
}

/// The paper's tetrahedron and prism match pictures checked into
/// `tests/reference/`. Regenerate them on purpose only:
/// `TPPS_UPDATE_REFERENCE=1 cargo test --test render reference`.
#[test]
fn reference_pictures() {
    let gpu = gpu();
    let options = RenderOptions::default();
    for name in ["tetrahedron", "prism"] {
        let source =
            std::fs::read_to_string(common::root().join(format!("examples/{name}.tpps"))).unwrap();
        let compiled = compile(name, &source, Method::Exact);
        let camera = Camera::default_for(&compiled.solid, 160, 120);
        let image = gpu
            .render(&compiled, &camera, &options, &Progress::hidden())
            .unwrap();
        let path = common::root().join(format!("tests/reference/{name}.png"));
        if std::env::var_os("TPPS_UPDATE_REFERENCE").is_some() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            image.save_png(&path).unwrap();
        }
        let reference = Image::load_png(&path).unwrap();
        let (mask, worst) = compare(&image, &reference, background(&options));
        assert!(
            mask <= 19,
            "{name}: {mask} pixels differ in coverage from the reference"
        );
        assert!(
            worst <= 4,
            "{name}: colours differ by {worst}/255 from the reference"
        );
    }
}

#[test]
fn every_shading_mode_and_the_paper_method_render() {
    let gpu = gpu();
    let source =
        std::fs::read_to_string(common::root().join("examples/cylinder-sector.tpps")).unwrap();
    for method in [Method::Exact, Method::Paper] {
        let compiled = compile("cylinder", &source, method);
        let camera = Camera::default_for(&compiled.solid, 64, 48);
        let mut distinct = std::collections::BTreeSet::new();
        for shade in [
            ShadeMode::Lambert,
            ShadeMode::Normals,
            ShadeMode::Iterations,
            ShadeMode::Faces,
        ] {
            let options = RenderOptions {
                shade,
                ..RenderOptions::default()
            };
            let image = gpu
                .render(&compiled, &camera, &options, &Progress::hidden())
                .unwrap();
            distinct.insert(image.rgba);
        }
        assert_eq!(
            distinct.len(),
            4,
            "{method:?}: each shading mode draws a different picture"
        );
    }
}

/// The benchmarks' GPU frame time: timestamps around every band's pass
/// where the device has them (lavapipe does), and more time for a frame with
/// more work.
#[test]
fn timestamps_time_the_frame_where_the_device_has_them() {
    let gpu = gpu();
    let source = std::fs::read_to_string(common::root().join("examples/cone.tpps")).unwrap();
    let compiled = compile("cone", &source, Method::Exact);
    let pipeline = gpu
        .pipeline(
            compiled.naga_module(),
            compiled.tree(),
            tpps::render::gpu::FORMAT,
        )
        .unwrap();
    let has = gpu
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY);
    let mut times = Vec::new();
    for size in [32, 512] {
        let camera = Camera::default_for(&compiled.solid, size, size);
        gpu.set_view(&pipeline, &camera, &RenderOptions::default());
        // The first draw of a pipeline also compiles it.
        gpu.draw_time(&pipeline, size, size).unwrap();
        times.push(gpu.draw_time(&pipeline, size, size).unwrap());
    }
    match (has, times[0], times[1]) {
        (true, Some(small), Some(large)) => assert!(
            small > std::time::Duration::ZERO && large > small,
            "32² took {small:?}, 512² {large:?}"
        ),
        (false, None, None) => {}
        other => panic!("timestamps {} but {other:?}", has),
    }
}

#[test]
fn supersampling_smooths_the_silhouette() {
    let gpu = gpu();
    let source = std::fs::read_to_string(common::root().join("examples/tetrahedron.tpps")).unwrap();
    let compiled = compile("tetrahedron", &source, Method::Exact);
    let camera = Camera::default_for(&compiled.solid, 64, 48);
    let colors = |samples| {
        let options = RenderOptions {
            samples,
            ..RenderOptions::default()
        };
        let image = gpu
            .render(&compiled, &camera, &options, &Progress::hidden())
            .unwrap();
        image
            .rgba
            .chunks(4)
            .map(|p| p.to_vec())
            .collect::<std::collections::BTreeSet<_>>()
            .len()
    };
    assert!(
        colors(3) > colors(1) + 5,
        "blended edge colours appear with 3×3 samples"
    );
}

#[test]
fn cli_renders_png_and_reports_bad_output_paths() {
    let out = std::env::temp_dir().join(format!("tpps-cli-{}.png", std::process::id()));
    let out_s = out.to_str().unwrap();
    let run = common::tpps(&[
        "render",
        "examples/prism.tpps",
        "-o",
        out_s,
        "--width",
        "40",
        "--height",
        "30",
        "--eye=-3,1.5,-2",
        "--cpu",
    ]);
    common::assert_succeeded(&run);
    let image = Image::load_png(&out).unwrap();
    assert_eq!((image.width, image.height), (40, 30));

    let bad = common::tpps(&[
        "render",
        "examples/prism.tpps",
        "-o",
        "/nonexistent/dir/x.png",
        "--width",
        "8",
        "--height",
        "8",
    ]);
    assert_eq!(bad.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(stderr.contains("cannot write"), "{stderr}");
    // Said before the render, which would be lost.
    assert!(stderr.contains("does not exist"), "{stderr}");

    // A still is written in the format its name says: JPEG for *.jpg; a
    // name of no still format is refused, nothing written.
    let jpeg = std::env::temp_dir().join(format!("tpps-cli-{}-x.jpg", std::process::id()));
    let size = ["--width", "8", "--height", "8", "--cpu"];
    let run = common::tpps(
        &[
            &[
                "render",
                "examples/prism.tpps",
                "-o",
                jpeg.to_str().unwrap(),
            ][..],
            &size,
        ]
        .concat(),
    );
    common::assert_succeeded(&run);
    let bytes = std::fs::read(&jpeg).unwrap();
    assert_eq!(&bytes[..3], &[0xff, 0xd8, 0xff], "a JPEG starts with SOI");
    for name in ["x.gif", "x.bmp"] {
        let other = std::env::temp_dir().join(format!("tpps-cli-{}-{name}", std::process::id()));
        let run = common::tpps(
            &[
                &[
                    "render",
                    "examples/prism.tpps",
                    "-o",
                    other.to_str().unwrap(),
                ][..],
                &size,
            ]
            .concat(),
        );
        assert_eq!(run.status.code(), Some(1), "{name}");
        assert!(
            String::from_utf8_lossy(&run.stderr).contains("*.png, *.jpg"),
            "{name}"
        );
        assert!(!other.exists(), "{name} written");
    }

    let paper_cpu = common::tpps(&[
        "render",
        "examples/prism.tpps",
        "-o",
        out_s,
        "--cpu",
        "--method",
        "paper",
    ]);
    assert_eq!(paper_cpu.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&paper_cpu.stderr).contains("paper's method needs a GPU"));
}

#[test]
fn without_an_adapter_render_says_so_and_uses_the_cpu() {
    let out = std::env::temp_dir().join(format!("tpps-fallback-{}.png", std::process::id()));
    // Only Vulkan, with no driver to load: no adapter at all.
    let run = common::tpps_command()
        .args([
            "render",
            "examples/tetrahedron.tpps",
            "--width",
            "32",
            "--height",
            "24",
            "--eye",
            "-3,1.5,-2",
            "-o",
        ])
        .arg(&out)
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent.json")
        .env("VK_DRIVER_FILES", "/nonexistent.json")
        .output()
        .unwrap();
    common::assert_succeeded(&run);
    let stderr = String::from_utf8_lossy(&run.stderr);
    let notes: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("on the CPU") && l.contains("no GPU adapter"))
        .collect();
    assert_eq!(notes.len(), 1, "one line says so: {stderr}");
    assert_eq!(Image::load_png(&out).unwrap().width, 32);
}

/// Decodes every frame of an APNG, and its frame delay.
fn apng_frames(path: &std::path::Path) -> (Vec<Image>, (u16, u16)) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let control = reader.info().animation_control.expect("an APNG");
    let mut frames = Vec::new();
    let mut delay = (0, 0);
    for _ in 0..control.num_frames {
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        let fc = reader.info().frame_control.expect("a frame control");
        delay = (fc.delay_num, fc.delay_den);
        buf.truncate(info.buffer_size());
        frames.push(Image {
            width: info.width,
            height: info.height,
            rgba: buf,
        });
    }
    assert_eq!(control.num_plays, 0, "loops forever");
    (frames, delay)
}

#[test]
fn turntables_are_full_turns_of_the_still_pictures() {
    let dir = std::env::temp_dir().join(format!("tpps-turntable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Renders the prism, small and on the CPU, into `out`.
    let render = |args: &[&str], out: &std::path::Path| {
        let size = ["--width", "48", "--height", "36", "--cpu", "-o"];
        let run = common::tpps(
            &[
                &["render", "examples/prism.tpps"][..],
                args,
                &size,
                &[out.to_str().unwrap()],
            ]
            .concat(),
        );
        common::assert_succeeded(&run);
    };
    let apng = dir.join("turn.png");
    render(&["--turntable", "4", "--fps", "10"], &apng);
    let (frames, delay) = apng_frames(&apng);
    assert_eq!(frames.len(), 4);
    assert_eq!(delay, (100, 1000));
    // Frame k is the picture from the first frame's azimuth + 90k degrees,
    // about one target at one distance (the least that frames every turn).
    let solid = tpps::check_source(
        &std::fs::read_to_string(common::root().join("examples/prism.tpps")).unwrap(),
    )
    .unwrap()
    .solid;
    let views = tpps::render::turntable(&View::default(), &[&solid], 4, 48, 36);
    let first = View::default().with_azimuth(&[&solid]).theta_deg.unwrap();
    let cpu = CpuRenderer::new(&solid);
    for (k, view) in views.iter().enumerate() {
        assert_eq!(view.theta_deg, Some(first + 90.0 * k as f64));
        assert_eq!(
            (view.target, view.distance),
            (views[0].target, views[0].distance)
        );
        let camera = view.camera(&[&solid], 48, 36);
        let still = cpu.render(&camera, &RenderOptions::default(), &Progress::hidden());
        assert!(still == frames[k], "frame {k} is not the still picture");
    }
    assert!(frames[0] != frames[1], "the solid turns");

    let gif = dir.join("turn.gif");
    render(&["--turntable", "3"], &gif);
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&gif).unwrap())
        .unwrap();
    let mut count = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height, frame.delay), (48, 36, 4));
        count += 1;
    }
    assert_eq!(count, 3);

    for (args, message) in [
        (
            vec!["--turntable", "3", "-o", "x.jpg"],
            "*.gif, *.png or *.apng",
        ),
        (
            vec!["--turntable", "3", "--eye", "5,5,5", "-o", "x.gif"],
            "not --eye",
        ),
        (vec!["--turntable", "0", "-o", "x.gif"], "turntable"),
        (vec!["--fps", "10", "-o", "x.png"], "--turntable"),
    ] {
        let bad = common::tpps(&[&["render", "examples/prism.tpps"][..], &args].concat());
        assert_eq!(
            bad.status.code(),
            Some(if message.starts_with('-') || message == "turntable" {
                2
            } else {
                1
            }),
            "{args:?}"
        );
        assert!(
            String::from_utf8_lossy(&bad.stderr).contains(message),
            "{args:?}: {}",
            String::from_utf8_lossy(&bad.stderr)
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `Renderer::depth`: the distance along each pixel's ray to the solid,
/// +inf where it misses, from the GPU (f32, its bytes read back exactly)
/// as from the CPU (f64); and `tpps render --depth` writes it as NPY.
#[test]
fn depth_images_agree_on_gpu_and_cpu() {
    use tpps::render::{Backend, Renderer};
    for name in ["ball", "tetrahedron", "overshooting-tube", "pillow"] {
        let source =
            std::fs::read_to_string(common::root().join(format!("examples/{name}.tpps"))).unwrap();
        let compiled = compile(name, &source, Method::Exact);
        let camera = View::default().camera(&[&compiled.solid], 64, 48);
        let options = RenderOptions::default();
        let on_gpu = Renderer::on_gpu(gpu(), &compiled)
            .unwrap()
            .depth(&camera, &options)
            .unwrap();
        let on_cpu = Renderer::new(&compiled, Backend::Cpu)
            .unwrap()
            .depth(&camera, &options)
            .unwrap();
        let radius = compiled.solid.bounds().radius;
        let (mut hits, mut masks) = (0, 0);
        for (g, c) in on_gpu.depth.iter().zip(&on_cpu.depth) {
            match (g.is_finite(), c.is_finite()) {
                (true, true) => {
                    hits += 1;
                    assert!(
                        ((g - c) as f64).abs() <= 1e-3 * radius,
                        "{name}: GPU {g}, CPU {c}"
                    );
                }
                (false, false) => assert_eq!(*g, f32::INFINITY, "{name}: a miss is +inf"),
                _ => masks += 1,
            }
        }
        assert!(hits > 150, "{name}: {hits} pixels on the solid");
        assert!(masks <= 3, "{name}: {masks} pixels hit on one only");
        // The image's corner misses; its centre sees the solid's near side,
        // nearer than the bounding sphere's centre.
        let distance = (camera.eye - compiled.solid.bounds().center).length() as f32;
        assert_eq!(on_cpu.at(0, 0), f32::INFINITY);
        assert!(on_cpu.at(32, 24) < distance, "{name}");
    }
    // The ball (radius 2 about the origin) seen through the centre of an
    // odd image: its near side at |eye| − 2, on both.
    let source = std::fs::read_to_string(common::root().join("examples/ball.tpps")).unwrap();
    let compiled = compile("ball", &source, Method::Exact);
    let view = View {
        target: Some(DVec3::ZERO),
        theta_deg: Some(20.0),
        phi_deg: 70.0,
        ..View::default()
    };
    let camera = view.camera(&[&compiled.solid], 33, 25);
    let near_side = camera.eye.length() - 2.0;
    for backend in [Backend::Gpu, Backend::Cpu] {
        let renderer = match backend {
            Backend::Gpu => Renderer::on_gpu(gpu(), &compiled).unwrap(),
            _ => Renderer::new(&compiled, backend).unwrap(),
        };
        let t = renderer
            .depth(&camera, &RenderOptions::default())
            .unwrap()
            .at(16, 12);
        assert!(
            ((t as f64) - near_side).abs() < 1e-4,
            "{backend:?}: {t}, not {near_side}"
        );
    }
    let out = std::env::temp_dir().join(format!("tpps-depth-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let (png, npy) = (out.join("ball.png"), out.join("ball.npy"));
    let run = common::tpps(&[
        "render",
        "examples/ball.tpps",
        "-o",
        png.to_str().unwrap(),
        "--width",
        "40",
        "--height",
        "30",
        "--depth",
        npy.to_str().unwrap(),
    ]);
    common::assert_succeeded(&run);
    let bytes = std::fs::read(&npy).unwrap();
    let array = npyz::NpyFile::new(&bytes[..]).unwrap();
    assert_eq!(array.shape(), &[30, 40]);
    let depth: Vec<f32> = array.into_vec().unwrap();
    assert_eq!(depth[0], f32::INFINITY);
    assert!(depth[15 * 40 + 20].is_finite());
    let refused = common::tpps(&[
        "render",
        "examples/ball.tpps",
        "-o",
        png.to_str().unwrap(),
        "--depth",
        out.join("ball.png").to_str().unwrap(),
    ]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("*.npy"));
    std::fs::remove_dir_all(&out).unwrap();
}

/// Every drawer refuses a picture past the largest side, and one of no
/// pixels, with the range it takes, before it allocates anything: a
/// solid's renderer and a scene's alike, on the CPU and the GPU.
#[test]
fn drawers_refuse_pictures_of_no_or_too_many_pixels() {
    let source = std::fs::read_to_string(common::root().join("examples/tetrahedron.tpps")).unwrap();
    let compiled = common::compiled("tetrahedron", &source, tpps::Method::Exact);
    let max = tpps::render::MAX_IMAGE_SIDE;
    let solid = [
        (compiled.clone(), None),
        (compiled.clone(), Some([1.0, 0.0, 0.0])),
    ];
    for backend in [tpps::render::Backend::Cpu, tpps::render::Backend::Gpu] {
        let drawers: [Box<dyn Draw>; 2] = [
            Box::new(tpps::render::Renderer::new(&compiled, backend).unwrap()),
            Box::new(tpps::render::scene::SceneRenderer::new(&solid, backend).unwrap()),
        ];
        for drawer in &drawers {
            for (width, height) in [(max + 1, 8), (8, 0)] {
                let camera = tpps::render::Camera {
                    width,
                    height,
                    ..Camera::default_for(&compiled.solid, 8, 8)
                };
                let options = RenderOptions::default();
                let refused = drawer.render(&camera, &options, &Progress::hidden());
                match refused {
                    Err(e @ tpps::render::RenderError::Size { .. }) => {
                        assert!(e.to_string().contains(&format!("1 to {max}")), "{e}")
                    }
                    other => panic!("{width}×{height}: {:?}", other.map(|_| ())),
                }
                assert!(drawer.depth(&camera, &options).is_err());
            }
        }
    }
}
