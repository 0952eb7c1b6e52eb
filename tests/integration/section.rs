//! Sections: the cut face of a plane through the solid, coloured by the
//! parameters of its points. GPU and CPU agree; every colour on the cut face
//! is parameters that M maps back onto the plane at that pixel; the cut face
//! of the tetrahedron is exactly where its closed form says.

use crate::common;

use tpps::geom::DVec3;
use tpps::render::camera::View;
use tpps::render::cpu::CpuRenderer;
use tpps::render::gpu::GpuRenderer;
use tpps::render::section::Plane;
use tpps::render::{Camera, Image, Progress, RenderOptions, ShadeMode};
use tpps::{Method, Variant};

const SECTIONED: Variant = Variant {
    method: Method::Exact,
    section: true,
};

use common::gpu;

fn compile(name: &str) -> tpps::Compiled {
    let source =
        std::fs::read_to_string(common::root().join(format!("examples/{name}.tpps"))).unwrap();
    tpps::compile_variant(&source, SECTIONED).unwrap()
}

/// A horizontal plane (z up) through the middle of the solid's box: the
/// default view looks down onto its cut face.
fn middle_plane(compiled: &tpps::Compiled) -> Plane {
    let b = compiled.solid.bounds();
    Plane::new(DVec3::Z, 0.5 * (b.min.z + b.max.z)).unwrap()
}

fn options(section: Plane, shade: ShadeMode) -> RenderOptions {
    RenderOptions {
        shade,
        section: Some(section),
        ..RenderOptions::default()
    }
}

/// The default view of the solid cut by `plane`, in face colours, and the
/// pixels on its cut face with their colours.
fn cut_face(
    gpu: &GpuRenderer,
    compiled: &tpps::Compiled,
    plane: Plane,
) -> (Camera, Vec<(u32, u32, [u8; 3])>) {
    let camera = Camera::default_for(&compiled.solid, 96, 72);
    let opts = options(plane, ShadeMode::Faces);
    let image = gpu
        .render(compiled, &camera, &opts, &Progress::hidden())
        .unwrap();
    let bg = opts.style.background.map(tpps::render::to_byte);
    (camera, cut_pixels(&image, bg))
}

fn cut_pixels(image: &Image, bg: [u8; 3]) -> Vec<(u32, u32, [u8; 3])> {
    let mut out = Vec::new();
    for r in 0..image.height {
        for c in 0..image.width {
            let p = image.pixel(c, r);
            let rgb = [p[0], p[1], p[2]];
            // A pixel in a face colour of `ShadeMode::Faces` is not on the
            // cut face; channels at x.5 may round either way.
            let face = tpps::render::shading::FACE_COLORS
                .iter()
                .any(|f| (0..3).all(|k| tpps::render::to_byte(f[k]).abs_diff(rgb[k]) <= 1));
            if rgb != bg && !face {
                out.push((c, r, rgb));
            }
        }
    }
    out
}

#[test]
fn gpu_and_cpu_cut_every_example_alike() {
    let gpu = gpu();
    for (name, _) in common::examples() {
        let compiled = compile(&name);
        let cpu = CpuRenderer::new(&compiled.solid);
        let b = compiled.solid.bounds();
        let planes = [
            middle_plane(&compiled),
            // A slanted one through the centre.
            Plane::new(DVec3::ONE, b.center.element_sum()).unwrap(),
        ];
        for plane in planes {
            for (theta, phi) in [(45.0, 60.0), (200.0, 40.0)] {
                let view = View {
                    theta_deg: Some(theta),
                    phi_deg: phi,
                    ..View::default()
                };
                let camera = view.camera(&[&compiled.solid], 64, 48);
                let opts = options(plane, ShadeMode::Lambert);
                let on_gpu = gpu
                    .render(&compiled, &camera, &opts, &Progress::hidden())
                    .unwrap();
                let on_cpu = cpu.render(&camera, &opts, &Progress::hidden());
                let differ = on_gpu
                    .rgba
                    .chunks(4)
                    .zip(on_cpu.rgba.chunks(4))
                    .filter(|(a, b)| (0..3).any(|k| a[k].abs_diff(b[k]) > 4))
                    .count();
                assert!(
                    differ <= 15,
                    "{name} {plane:?} from {theta}°: {differ} of 3072 pixels differ"
                );
            }
        }
    }
}

/// Parameters shown as a colour, back in their ranges.
fn params_of(rgb: [u8; 3], solid: &tpps::solid::Solid) -> [f64; 3] {
    [0, 1, 2].map(|k| solid.ranges()[k].lerp(rgb[k] as f64 / 255.0))
}

#[test]
fn cut_face_colours_are_parameters_of_the_point_seen() {
    let gpu = gpu();
    for name in ["ball", "torus-sector", "twisted-prism", "pillow", "cone"] {
        let compiled = compile(name);
        let plane = middle_plane(&compiled);
        let (camera, cut) = cut_face(gpu, &compiled, plane);
        assert!(
            cut.len() > 100,
            "{name}: {} pixels on the cut face",
            cut.len()
        );

        let tape =
            tpps::expr::Tape::new(compiled.solid.graph(), &compiled.solid.point_and_jacobian());
        let frame = camera.frame();
        let radius = compiled.solid.bounds().radius;
        for (c, r, rgb) in cut {
            let e = tape.eval(params_of(rgb, &compiled.solid));
            let m = DVec3::from_slice(&e[0..3]);
            // The point the pixel's ray meets the plane at.
            let dir = camera.direction(&frame, c as f64 + 0.5, r as f64 + 0.5);
            let t = -plane.side(camera.eye) / plane.normal.dot(dir);
            let seen = camera.eye + t * dir;
            // One colour step in each parameter moves M this far.
            let step: f64 = (0..3)
                .map(|k| {
                    let column = DVec3::from_slice(&e[3 + 3 * k..6 + 3 * k]).length();
                    column * compiled.solid.ranges()[k].width() / 255.0
                })
                .sum();
            let off = m.distance(seen);
            assert!(
                off <= step + 1e-3 * radius,
                "{name}: pixel ({c}, {r}) shows {rgb:?}, whose point is {off} from the one seen (step {step})"
            );
        }
    }
}

#[test]
fn the_tetrahedron_is_cut_where_its_closed_form_says() {
    let gpu = gpu();
    let compiled = compile("tetrahedron");
    // The example's corners.
    let [a, b, c, d] = [
        DVec3::ZERO,
        DVec3::new(3.0, 5.0, 0.0),
        DVec3::new(8.0, 3.0, 0.0),
        DVec3::new(4.0, 2.0, 7.0),
    ];
    let plane = Plane::new(DVec3::Z, 2.0).unwrap();
    let (camera, cut) = cut_face(gpu, &compiled, plane);
    let cut: std::collections::HashSet<(u32, u32)> =
        cut.into_iter().map(|(c, r, _)| (c, r)).collect();
    let det = |x: DVec3, y: DVec3, z: DVec3| x.dot(y.cross(z));
    let frame = camera.frame();
    let (mut inside, mut wrong) = (0, 0);
    for r in 0..72 {
        for col in 0..96 {
            let dir = camera.direction(&frame, col as f64 + 0.5, r as f64 + 0.5);
            let t = -plane.side(camera.eye) / plane.normal.dot(dir);
            let p = camera.eye + t * dir;
            // Barycentric coordinates of p in ABCD.
            let whole = det(b - a, c - a, d - a);
            let bary = [
                det(b - p, c - p, d - p) / whole,
                det(p - a, c - a, d - a) / whole,
                det(b - a, p - a, d - a) / whole,
                det(b - a, c - a, p - a) / whole,
            ];
            let min = bary.iter().cloned().fold(f64::INFINITY, f64::min);
            // Pixels within a hair of an edge may go either way.
            if min.abs() < 0.01 {
                continue;
            }
            inside += (min > 0.0) as usize;
            wrong += ((min > 0.0) != cut.contains(&(col, r))) as usize;
        }
    }
    assert!(inside > 100, "the cut face has {inside} pixels");
    assert_eq!(
        wrong, 0,
        "pixels where the cut face and the closed form disagree"
    );
}

#[test]
fn the_cli_cuts_and_explains_bad_planes() {
    let out = std::env::temp_dir().join(format!("tpps-section-{}.png", std::process::id()));
    let out_s = out.to_str().unwrap();
    let size = ["--width", "48", "--height", "36"];
    for extra in [&[][..], &["--cpu"][..]] {
        let run = common::tpps(
            &[
                &[
                    "render",
                    "examples/ball.tpps",
                    "--section",
                    "y = 0.5",
                    "-o",
                    out_s,
                ][..],
                &size,
                extra,
            ]
            .concat(),
        );
        common::assert_succeeded(&run);
        let image = Image::load_png(&out).unwrap();
        let bg = RenderOptions::default()
            .style
            .background
            .map(tpps::render::to_byte);
        assert!(image.rgba.chunks(4).any(|p| p[..3] != bg));
    }
    for (args, code, message) in [
        (
            vec!["--section", "y = 0.5", "--method", "paper"],
            1,
            "needs the exact method",
        ),
        (vec!["--section", "y + w = 1"], 2, "column 5"),
        (vec!["--section", "0 = 1"], 2, "not 0"),
    ] {
        let run = common::tpps(
            &[
                &["render", "examples/ball.tpps", "-o", out_s][..],
                &size,
                &args,
            ]
            .concat(),
        );
        assert_eq!(run.status.code(), Some(code), "{args:?}");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
    std::fs::remove_file(&out).ok();
}
