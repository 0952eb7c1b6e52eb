//! What a new user meets first: the default view frames the z-up examples
//! and shows their depth, the light tells faces apart, impossible cameras
//! are refused, an empty picture is warned about, and the legends of the
//! heat map and the face colours are printed.

use crate::common;
use tpps::render::Draw;

use std::collections::BTreeMap;
use tpps::render::cpu::CpuRenderer;
use tpps::render::shading::FACE_COLORS;
use tpps::render::{to_byte, Camera, Image, Progress, RenderOptions, ShadeMode};

const SIZE: (u32, u32) = (160, 120);

fn faces_picture(solid: &tpps::solid::Solid, camera: &Camera) -> Image {
    let options = RenderOptions {
        shade: ShadeMode::Faces,
        ..RenderOptions::default()
    };
    CpuRenderer::new(solid).render(camera, &options, &Progress::hidden())
}

/// The face each pixel shows (by its colour), None on the background.
fn face_of(pixel: [u8; 4]) -> Option<usize> {
    FACE_COLORS
        .iter()
        .position(|c| (0..3).all(|k| to_byte(c[k]).abs_diff(pixel[k]) <= 1))
}

/// Every example, from the default camera, is centred and fills a good
/// part of the picture; a polyhedron shows at least two faces (with a
/// pixel share of 2% of the solid's each), so it looks solid.
#[test]
fn the_default_view_frames_every_example_and_shows_its_depth() {
    for (name, source) in common::examples() {
        let solid = common::solid(&source);
        let camera = Camera::default_for(&solid, SIZE.0, SIZE.1);
        let image = faces_picture(&solid, &camera);
        let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0, 0));
        let mut shown: BTreeMap<usize, usize> = BTreeMap::new();
        for r in 0..SIZE.1 {
            for c in 0..SIZE.0 {
                if let Some(face) = face_of(image.pixel(c, r)) {
                    *shown.entry(face).or_default() += 1;
                    lo = (lo.0.min(c), lo.1.min(r));
                    hi = (hi.0.max(c), hi.1.max(r));
                }
            }
        }
        let covered: usize = shown.values().sum();
        assert!(covered > 0, "{name}: nothing in the picture");
        let centre = ((lo.0 + hi.0) as f64 / 2.0, (lo.1 + hi.1) as f64 / 2.0);
        assert!(
            (centre.0 - SIZE.0 as f64 / 2.0).abs() < 0.05 * SIZE.0 as f64
                && (centre.1 - SIZE.1 as f64 / 2.0).abs() < 0.05 * SIZE.1 as f64,
            "{name}: centred at {centre:?}"
        );
        let span = ((hi.0 - lo.0 + 1) as f64 / SIZE.0 as f64)
            .max((hi.1 - lo.1 + 1) as f64 / SIZE.1 as f64);
        assert!(
            span > 0.7 && span <= 0.85,
            "{name}: spans {span:.2} of the picture"
        );
        let faces = shown.values().filter(|&&n| n * 50 > covered).count();
        // A polyhedron seen flat on looks like a polygon; a curved solid
        // shows its depth in its shading even with one face in view.
        let polyhedron = tpps::plan::BoundaryPlan::of(&solid)
            .surfaces
            .iter()
            .all(|s| s.kind.is_closed_form() || !s.kind.is_boundary());
        if polyhedron {
            assert!(faces >= 2, "{name}: shows {shown:?}");
        }
    }
}

/// In the default light, the faces of the prism that the default view
/// shows differ in brightness (a headlight lit them alike).
#[test]
fn the_light_tells_faces_apart() {
    let source = std::fs::read_to_string(common::root().join("examples/prism.tpps")).unwrap();
    let solid = common::solid(&source);
    let camera = Camera::default_for(&solid, SIZE.0, SIZE.1);
    let faces = faces_picture(&solid, &camera);
    let lit =
        CpuRenderer::new(&solid).render(&camera, &RenderOptions::default(), &Progress::hidden());
    let mut sums: BTreeMap<usize, (u64, u64)> = BTreeMap::new();
    for r in 0..SIZE.1 {
        for c in 0..SIZE.0 {
            if let Some(face) = face_of(faces.pixel(c, r)) {
                let entry = sums.entry(face).or_default();
                entry.0 += lit.pixel(c, r)[0] as u64;
                entry.1 += 1;
            }
        }
    }
    let reds: Vec<u64> = sums
        .values()
        .filter(|(_, n)| *n > 100)
        .map(|(sum, n)| sum / n)
        .collect();
    assert!(
        reds.len() >= 3,
        "the prism shows its top and two sides: {sums:?}"
    );
    for (i, a) in reds.iter().enumerate() {
        for b in &reds[i + 1..] {
            assert!(a.abs_diff(*b) >= 12, "faces lit alike: {reds:?}");
        }
    }
}

fn render(args: &[&str]) -> (std::process::Output, std::path::PathBuf) {
    let out = std::env::temp_dir().join(format!(
        "tpps-first-look-{}-{}.png",
        std::process::id(),
        args.join("_").replace(['/', ' ', '='], "-")
    ));
    let run = common::tpps(
        &[
            &[
                "render",
                "examples/tetrahedron.tpps",
                "--cpu",
                "--width",
                "32",
                "--height",
                "24",
            ][..],
            args,
            &["-o", out.to_str().unwrap()],
        ]
        .concat(),
    );
    (run, out)
}

#[test]
fn impossible_cameras_are_refused_before_anything_is_written() {
    for (args, says) in [
        (&["--fov", "0"][..], "field of view"),
        (&["--fov", "180"], "field of view"),
        (&["--distance", "0"], "above 0"),
        (&["--distance", "inf"], "finite"),
        (&["--theta", "nan"], "finite"),
        (
            &["--eye", "1,1,1", "--look-at", "1,1,1"],
            "the eye is at the point",
        ),
        (&["--up", "0,0,0"], "must not be zero"),
        // Colours take a file's scale, 0..1; bytes are pointed to #rrggbb.
        (&["--color", "205,127,50"], "write #cd7f32"),
    ] {
        let (run, out) = render(args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{args:?} was accepted");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote a picture");
    }
}

#[test]
fn an_empty_picture_is_warned_about_with_its_reason() {
    for (args, says) in [
        (
            &["--look-at", "100,100,100", "--distance", "1"][..],
            "the camera does not see it",
        ),
        (&["--section", "z = -1"], "the section keeps none of it"),
    ] {
        let (run, out) = render(args);
        common::assert_succeeded(&run);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(
            stderr.contains("warning: the image shows nothing"),
            "{args:?}: {stderr}"
        );
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(out.exists());
    }
    let (run, _) = render(&[]);
    assert!(!String::from_utf8_lossy(&run.stderr).contains("warning"));
}

#[test]
fn render_says_what_drew_and_what_the_colours_mean() {
    let (run, _) = render(&["--shade", "iterations"]);
    common::assert_succeeded(&run);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("on the CPU"), "{stderr}");
    let scale = stderr
        .lines()
        .find_map(|l| l.strip_prefix("heat map: black 0 to white "))
        .and_then(|l| l.split(' ').next())
        .and_then(|n| n.parse::<u32>().ok())
        .unwrap_or_else(|| panic!("no scale printed: {stderr}"));
    assert!(
        (1..200).contains(&scale),
        "the tetrahedron's own maximum: {scale}"
    );
    let (run, _) = render(&["--shade", "iterations", "--scale", "7"]);
    assert!(String::from_utf8_lossy(&run.stderr).contains("white 7 Newton steps"));

    let (run, _) = render(&["--shade", "faces"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    let legend = stderr
        .lines()
        .find(|l| l.starts_with("faces: "))
        .unwrap_or_else(|| panic!("no legend: {stderr}"));
    // The tetrahedron's boundary faces: u=0, u=1, v=1 and w=0 (v=0 and w=1
    // collapse to an edge and a point).
    for face in ["u=0 red", "u=1 orange", "v=1 sky blue", "w=0 violet"] {
        assert!(legend.contains(face), "{legend}");
    }
}

/// `--edges` draws lines exactly where the face seen changes (borders and
/// silhouettes), on the GPU as on the CPU.
#[test]
fn edges_are_drawn_where_the_face_changes() {
    let source = std::fs::read_to_string(common::root().join("examples/prism.tpps")).unwrap();
    let compiled = tpps::compile(&source).unwrap();
    let camera = Camera::default_for(&compiled.solid, SIZE.0, SIZE.1);
    let faces = faces_picture(&compiled.solid, &camera);
    let options = RenderOptions {
        edges: true,
        ..RenderOptions::default()
    };
    let edge = tpps::render::shading::EDGE_COLOR.map(to_byte);
    let on_cpu = tpps::render::Renderer::new(&compiled, tpps::render::Backend::Cpu)
        .unwrap()
        .render(&camera, &options, &Progress::hidden())
        .unwrap();
    let on_gpu = common::gpu()
        .render(&compiled, &camera, &options, &Progress::hidden())
        .unwrap();
    let lines = |image: &Image| -> Vec<(u32, u32)> {
        (0..SIZE.1)
            .flat_map(|r| (0..SIZE.0).map(move |c| (c, r)))
            .filter(|&(c, r)| image.pixel(c, r)[..3] == edge)
            .collect()
    };
    let cpu_lines = lines(&on_cpu);
    assert!(cpu_lines.len() > 200, "{} edge pixels", cpu_lines.len());
    for &(c, r) in &cpu_lines {
        let here = face_of(faces.pixel(c, r));
        let right = (c + 1 < SIZE.0).then(|| face_of(faces.pixel(c + 1, r)));
        let below = (r + 1 < SIZE.1).then(|| face_of(faces.pixel(c, r + 1)));
        assert!(
            right.is_some_and(|f| f != here) || below.is_some_and(|f| f != here),
            "an edge pixel at ({c}, {r}) inside one face"
        );
    }
    let gpu_lines = lines(&on_gpu);
    let differ = cpu_lines.iter().filter(|p| !gpu_lines.contains(p)).count()
        + gpu_lines.iter().filter(|p| !cpu_lines.contains(p)).count();
    assert!(differ * 20 < cpu_lines.len(), "{differ} edge pixels differ");
}

/// The command line's smaller promises: several files to check, a denied
/// warning said as a failure, NO_COLOR, SPIR-V to a pipe, flags refused
/// where they would do nothing, and `--up` turning the picture.
#[test]
fn the_command_line_keeps_its_small_promises() {
    let run = common::tpps(&[
        "check",
        "examples/prism.tpps",
        "tests/diagnostics/W0001-not-affine.tpps",
        "--deny-warnings",
    ]);
    assert_eq!(run.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("examples/prism.tpps: ok, 0 warnings"),
        "{stdout}"
    );
    assert!(
        stdout.contains("W0001-not-affine.tpps: failed, 1 warning (denied by --deny-warnings)"),
        "{stdout}"
    );

    let coloured = common::tpps_command()
        .args(["check", "tests/diagnostics/E0002-unknown-name.tpps"])
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&coloured.stderr).contains('\u{1b}'));

    // stdout is a pipe here: SPIR-V may go to it.
    let spirv = common::tpps(&["compile", "examples/prism.tpps", "--target", "spirv"]);
    common::assert_succeeded(&spirv);
    assert_eq!(&spirv.stdout[..4], &0x0723_0203u32.to_le_bytes());

    for args in [
        &["--target", "wgsl", "--stage", "vertex"][..],
        &["--target", "msl", "--up", "0,1,0"],
    ] {
        let run = common::tpps(&[&["compile", "examples/prism.tpps"][..], args].concat());
        assert_eq!(run.status.code(), Some(1), "{args:?}");
        assert!(run.stdout.is_empty(), "{args:?}");
    }

    // A tall box (z up) stands upright seen from the front; with x as the
    // vertical it lies along the picture.
    let tall = std::env::temp_dir().join(format!("tpps-tall-{}.tpps", std::process::id()));
    std::fs::write(&tall, "M = (u, v, 4*w)\n").unwrap();
    let extent = |up: &str| {
        let out = tall.with_extension(format!("{}.png", up.replace(',', "_")));
        let run = common::tpps(&[
            "render",
            tall.to_str().unwrap(),
            "--cpu",
            "--theta=0",
            "--phi=90",
            "--up",
            up,
            "--width=64",
            "--height=64",
            "-o",
            out.to_str().unwrap(),
        ]);
        common::assert_succeeded(&run);
        let image = Image::load_png(&out).unwrap();
        let bg = RenderOptions::default().style.background.map(to_byte);
        let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0, 0));
        for r in 0..image.height {
            for c in 0..image.width {
                if image.pixel(c, r)[..3] != bg {
                    lo = (lo.0.min(c), lo.1.min(r));
                    hi = (hi.0.max(c), hi.1.max(r));
                }
            }
        }
        (hi.0 - lo.0 + 1, hi.1 - lo.1 + 1)
    };
    let (w, h) = extent("0,0,1");
    assert!(h > 3 * w, "upright: {w}×{h}");
    let (w, h) = extent("1,0,0");
    assert!(w > 3 * h, "lying: {w}×{h}");
}

/// A folded solid is warned about with where it folds, `check --stats`
/// shows det J's range, and `export` refuses to write a mesh of its faces
/// (which would not bound its image).
#[test]
fn a_folded_solid_is_named_and_not_meshed() {
    let folded = "tests/diagnostics/W0002-folds.tpps";
    let run = common::tpps(&["check", "--stats", folded]);
    common::assert_succeeded(&run);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("warning[W0002]"), "{stderr}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stats = stdout
        .lines()
        .find(|l| l.starts_with("det J: "))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(stats.contains("folds"), "{stats}");
    let unfolded = common::tpps(&["check", "--stats", "examples/ball.tpps"]);
    assert!(String::from_utf8_lossy(&unfolded.stdout).contains("no fold found"));

    let mesh = std::env::temp_dir().join(format!("tpps-folded-{}.stl", std::process::id()));
    let run = common::tpps(&["export", folded, "-o", mesh.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("the solid folds"));
    assert!(!mesh.exists());
}

/// A file's name says what it holds: `-o shader.vert` writes the vertex
/// stage (glslang takes a .vert file as one), `.frag` the fragment stage,
/// and a `--stage` that disagrees with the name is refused. A segment of
/// one point is refused. A file that cannot be read is an error for
/// `serve` as for `view`, before anything is served.
#[test]
fn names_and_missing_files_are_taken_at_their_word() {
    let dir = std::env::temp_dir().join(format!("tpps-stage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, entry, other) in [
        ("shader.vert", "gl_Position", "gl_FragCoord"),
        ("shader.frag", "gl_FragCoord", "gl_Position ="),
    ] {
        let out = dir.join(name);
        let run = common::tpps(&["compile", "examples/ball.tpps", "-o", out.to_str().unwrap()]);
        common::assert_succeeded(&run);
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.contains(entry) && !text.contains(other), "{name}");
        let checked = common::run_tool("glslangValidator", &[out.as_os_str()]);
        assert!(
            checked.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&checked.stdout)
        );
    }
    let vert = dir.join("shader.vert");
    let run = common::tpps(&[
        "compile",
        "examples/ball.tpps",
        "--stage",
        "fragment",
        "-o",
        vert.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    let said = String::from_utf8_lossy(&run.stderr);
    assert!(
        said.contains("names a vertex stage file, but --stage fragment"),
        "{said}"
    );
    // fs_embed is a fragment stage: a .frag file holds it.
    let frag = dir.join("embed.frag");
    let run = common::tpps(&[
        "compile",
        "examples/ball.tpps",
        "--stage",
        "embed",
        "-o",
        frag.to_str().unwrap(),
    ]);
    common::assert_succeeded(&run);
    let run = common::tpps(&[
        "intersect",
        "examples/ball.tpps",
        "--from",
        "1,2,3",
        "--to",
        "1,2,3",
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("one point"));
    let run = common::tpps(&["serve", "nosuch.tpps", "--port", "0"]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("cannot read `nosuch.tpps`"));
}
