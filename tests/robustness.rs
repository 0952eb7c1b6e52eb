//! Bad input never panics: grammar-shaped random sources end in diagnostics
//! or in a module that naga validates; runtime NaN and infinity are not hits;
//! over-large images are refused with a message.

mod common;

use proptest::prelude::*;
use tpps::render::cpu::CpuRenderer;
use tpps::render::gpu::GpuRenderer;
use tpps::render::{Camera, Progress, RenderOptions};

/// Pieces of the language, good and bad, for random sources.
const TOKENS: [&str; 40] = [
    "A",
    "B",
    "M",
    "s",
    "u",
    "v",
    "w",
    "pi",
    "=",
    "+",
    "-",
    "*",
    "/",
    "^",
    "~",
    "(",
    ")",
    ",",
    "[",
    "]",
    "\n",
    ";",
    "0",
    "1",
    "0.5",
    "1e-3",
    "1e40",
    "2",
    "sqrt(",
    "ln(",
    "atan2(",
    "pow(",
    "sin(",
    "param",
    "in",
    "(0, 0, 0)",
    "(1, 2, 3)",
    "# c\n",
    "u*v",
    "1/(u - 0.5)",
];

fn source() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(&TOKENS[..]), 0..40).prop_map(|t| t.join(" "))
}

/// Sources that are often valid: a point equation from random parts.
fn solid_source() -> impl Strategy<Value = String> {
    let scalar = prop::sample::select(
        &[
            "u",
            "v",
            "w",
            "~u",
            "u*v",
            "sqrt(u)",
            "1/(v + 1)",
            "sin(pi*w)",
            "u^3",
            "2",
        ][..],
    );
    (prop::collection::vec(scalar, 4), prop::sample::select(&["", "param v in [0, pi]\n", "param u in [-1, 1]\n"][..]))
        .prop_map(|(s, param)| {
            format!(
                "{param}A = (0, 0, 0)\nB = (1, 0, 0)\nC = (0, 1, {})\nM = A*{}*{} + B*~{} + C*{}*{}\n",
                s[0], s[1], s[2], s[1], s[3], s[1]
            )
        })
}

fn check_invariant(source: &str) -> Result<(), TestCaseError> {
    let outcome = std::panic::catch_unwind(|| tpps::compile(source));
    let result = outcome.map_err(|_| TestCaseError::fail(format!("panic on {source:?}")))?;
    match result {
        Ok(compiled) => {
            let info = naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::empty(),
            )
            .validate(compiled.naga_module());
            prop_assert!(info.is_ok(), "invalid module for {source:?}");
            // Meshing never panics: a mesh or a message.
            let mesh = std::panic::catch_unwind(|| tpps::mesh::tessellate(&compiled.solid, 8));
            prop_assert!(mesh.is_ok(), "mesh export panics on {source:?}");
        }
        Err(diagnostics) => {
            prop_assert!(diagnostics.has_errors(), "an error for {source:?}");
            for d in diagnostics.iter() {
                for label in &d.labels {
                    prop_assert!(label.span.end <= source.len(), "label inside the source");
                }
            }
            // Rendering the diagnostics never panics either.
            let _ = diagnostics.render("fuzz.tpps", source, false);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn token_soup_never_panics(source in source()) {
        check_invariant(&source)?;
    }

    #[test]
    fn random_solids_compile_or_explain(source in solid_source()) {
        check_invariant(&source)?;
    }

    #[test]
    fn arbitrary_text_never_panics(source in "\\PC{0,80}") {
        check_invariant(&source)?;
    }
}

/// Inputs the fuzzer found, kept as regression tests (`fuzz/`): each ends
/// in diagnostics or a valid module, and quickly (one was exponential).
#[test]
fn fuzz_regressions() {
    let dir = common::root().join("tests/fuzz-regressions");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        let start = std::time::Instant::now();
        check_invariant(&String::from_utf8_lossy(&bytes)).unwrap();
        let took = start.elapsed();
        assert!(
            took < std::time::Duration::from_secs(5),
            "{} took {took:?}",
            path.display()
        );
    }
}

#[test]
fn nan_and_infinity_are_not_hits() {
    let gpu = GpuRenderer::new().expect("a GPU adapter (CI installs lavapipe)");
    let options = RenderOptions::default();
    let bg = options.style.background.map(tpps::render::to_byte);
    for source in [
        "A = (0, 0, 0)\nB = (2, 0, 0)\nC = (0, 2, 0)\nD = (0, 0, 2)\nM = A*~u + B*u*~v + C*v*~w*sqrt(u - 0.5) + D*w + C*(v - v*~w*sqrt(u - 0.5))",
        "M = (2*u, 2*v, 2*w + 0.1/(u - 0.5))",
    ] {
        let compiled = tpps::compile(source).unwrap();
        let camera = Camera::default_for(&compiled.solid.bounds(), 64, 48);
        let on_gpu = gpu.render(&compiled, &camera, &options, &Progress::hidden()).unwrap();
        let on_cpu = CpuRenderer::new(&compiled.solid).render(&camera, &options, &Progress::hidden());
        for image in [&on_gpu, &on_cpu] {
            // Lambert never goes black (ambient 0.1): black is a NaN pixel.
            assert!(image.rgba.chunks(4).all(|p| p[..3] != [0, 0, 0]), "{source}: a NaN pixel");
        }
        let hits = |i: &tpps::render::Image| i.rgba.chunks(4).filter(|p| p[..3] != bg).count();
        assert!(hits(&on_cpu) > 50, "{source}: the defined part is drawn");
        let differ = on_gpu.rgba.chunks(4).zip(on_cpu.rgba.chunks(4)).filter(|(a, b)| (a[..3] == bg) != (b[..3] == bg)).count();
        assert!(differ <= 12, "{source}: GPU and CPU agree on what is hit ({differ} pixels differ)");
    }
}

#[test]
fn oversized_images_are_refused_with_a_message() {
    for cpu in [false, true] {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_tpps"));
        cmd.args([
            "render",
            "examples/tetrahedron.tpps",
            "-o",
            "/tmp/never.png",
            "--width",
            "100000",
            "--height",
            "100000",
        ]);
        if cpu {
            cmd.arg("--cpu");
        }
        let out = cmd.current_dir(common::root()).output().unwrap();
        assert_eq!(out.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("larger than"), "{stderr}");
    }
}
