//! Bad input never panics, and every accepted program works end to end
//! (`common/end_to_end.rs`): grammar-shaped random sources, wild solids and
//! the inputs of an outside fuzz campaign end in diagnostics or in shaders
//! every consumer accepts and pictures the GPU and CPU agree on; runtime
//! NaN and infinity are not hits; over-large images are refused with a
//! message.

use crate::common;
use crate::common::end_to_end;

use proptest::prelude::*;
use tpps::render::cpu::CpuRenderer;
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

/// The end-to-end invariant without the GPU (the token soups are many).
fn check_invariant(source: &str) -> Result<(), TestCaseError> {
    end_to_end::check(source, None).map_err(|e| TestCaseError::fail(format!("{e}: {source:?}")))
}

use common::gpu;

/// `a0 = u`, then `a{i} = step(a{i-1})` for i < n (`a` in `step` stands for
/// the previous link): the lines, and the last link's name.
fn chain(n: usize, step: &str) -> (String, String) {
    let mut lines = String::from("a0 = u\n");
    for i in 1..n {
        lines += &format!("a{i} = {}\n", step.replace('a', &format!("a{}", i - 1)));
    }
    (lines, format!("a{}", n - 1))
}

/// One scalar of a wild solid: a long chain, a deep nesting of
/// definitions, a long flat sum or product, a value that leaves f32, or a
/// function at the edge of its domain.
fn wild_scalar() -> impl Strategy<Value = (String, String)> {
    let step = prop::sample::select(
        &[
            "a*u",
            "1/(a + 2)",
            "a^u",
            "pow(a, v)",
            "sqrt(a) + u",
            "sin(a)",
            "a + u",
            "a*a",
            "(a + v)/2",
        ][..],
    );
    let chain = (step, 1usize..400).prop_map(|(f, n)| chain(n, f));
    let nested = (
        prop::sample::select(&["sin", "sqrt", "exp", "atan", "abs", "cos"][..]),
        1usize..60,
    )
        .prop_map(|(f, n)| {
            (
                String::new(),
                format!("{}u{}", format!("{f}(").repeat(n), ")".repeat(n)),
            )
        });
    let flat = (
        prop::sample::select(&["u", "u*v", "u^2", "~u", "2*u", "u/3"][..]),
        prop::sample::select(&["+", "-", "*"][..]),
        1usize..500,
    )
        .prop_map(|(t, op, n)| (String::new(), format!("({})", vec![t; n].join(op))));
    let distinct = (1usize..250).prop_map(|n| {
        (
            String::new(),
            (1..=n)
                .map(|k| format!("u^{k}/{k}"))
                .collect::<Vec<_>>()
                .join(" + "),
        )
    });
    let large = prop::sample::select(
        &[
            "exp(100*u)",
            "u^-32",
            "u*3e38",
            "exp(exp(5*u))",
            "1e18 + u",
            "1e10 + u",
            "1/(u - 0.5)",
            "u^66",
            "(2*u - 1)^67",
        ][..],
    )
    .prop_map(|e| (String::new(), e.to_string()));
    let edge = prop::sample::select(
        &[
            "acos(w)",
            "asin(2*w - 1)",
            "ln(u)",
            "sqrt(u - 0.5)",
            "tan(pi*u/2)",
            "atan2(u - 0.5, v - 0.5)",
            "abs(u - 0.5)",
            "pow(u - 0.5, 0.5)",
            "exp(-1/u)",
        ][..],
    )
    .prop_map(|e| (String::new(), e.to_string()));
    prop_oneof![chain, nested, flat, distinct, large, edge]
}

/// A solid with one wild coordinate, sometimes over an extreme range.
fn wild_solid() -> impl Strategy<Value = String> {
    let range = prop::sample::select(
        &[
            "",
            "param v in [0, 1e20]\n",
            "param u in [0, 1e30]\n",
            "param u in [1e8, 100000001]\n",
            "param w in [-1e-30, 1e-30]\n",
            "param v in [0, 2*pi]\n",
            "param u in [-1, 1]\n",
        ][..],
    );
    (wild_scalar(), range, 0usize..3).prop_map(|((lines, e), range, axis)| {
        let mut xyz = ["u".to_string(), "v".to_string(), "w".to_string()];
        xyz[axis] = format!("{} + 0.1*({e})", ["u", "v", "w"][axis]);
        format!("{range}{lines}M = ({}, {}, {})\n", xyz[0], xyz[1], xyz[2])
    })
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

proptest! {
    // 48 solids drawn afresh every run (the certified search draws the
    // steep flat face, x = u + 0.1*(u + u^2/2 + … + u^153/153), that the
    // sampled one missed near u = 1: `hard_solids` holds it).
    #![proptest_config(ProptestConfig {
        cases: 48,
        ..ProptestConfig::default()
    })]

    /// Long chains, deep nesting, long sums and products, values past f32,
    /// extreme ranges and functions at their domain edges, with the GPU.
    #[test]
    fn wild_solids_hold_end_to_end(source in wild_solid()) {
        end_to_end::check(&source, Some(gpu())).map_err(|e| TestCaseError::fail(format!("{e}: {source:?}")))?;
    }
}

/// Inputs the fuzzer found, kept as regression tests (`fuzz/`): each ends
/// in diagnostics or a valid module, and quickly (one was exponential).
#[test]
fn fuzz_regressions() {
    let dir = common::root().join("tests/fuzz-regressions");
    let files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .collect();
    // The fuzzers' findings are kept there; an empty folder would pass
    // the loop below without checking anything.
    assert!(files.len() >= 3, "tests/fuzz-regressions lost its files");
    for path in files {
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
    let gpu = gpu();
    let options = RenderOptions::default();
    let bg = options.style.background.map(tpps::render::to_byte);
    for source in [
        "A = (0, 0, 0)\nB = (2, 0, 0)\nC = (0, 2, 0)\nD = (0, 0, 2)\nM = A*~u + B*u*~v + C*v*~w*sqrt(u - 0.5) + D*w + C*(v - v*~w*sqrt(u - 0.5))",
        "M = (2*u, 2*v, 2*w + 0.1/(u - 0.5))",
        // Defined on half its box, with an infinite derivative at u = 0
        // (the middle of a face's one cell, before partial faces got the
        // most cells): GPU and CPU drew different faces.
        "param u in [-1, 1]\nM = (u, v + 0.1*sqrt(u), w)",
    ] {
        let compiled = tpps::compile(source).unwrap();
        let camera = Camera::default_for(&compiled.solid, 64, 48);
        let on_gpu = gpu.render(&compiled, &camera, &options, &Progress::hidden()).unwrap();
        let on_cpu = CpuRenderer::new(&compiled.solid).render(&camera, &options, &Progress::hidden());
        for image in [&on_gpu, &on_cpu] {
            // Lambert never goes black (ambient 0.1): black is a NaN pixel.
            assert!(image.rgba.chunks(4).all(|p| p[..3] != [0, 0, 0]), "{source}: a NaN pixel");
        }
        let hits = |i: &tpps::render::Image| i.rgba.chunks(4).filter(|p| p[..3] != bg).count();
        assert!(hits(&on_cpu) > 50, "{source}: the defined part is drawn");
        let differ = end_to_end::mask_differences(&on_gpu, &on_cpu, bg);
        assert!(differ <= 12, "{source}: GPU and CPU agree on what is hit ({differ} pixels differ)");
    }
}

/// A picture's side is refused at the flag, with the range tpps takes:
/// too large, none, or negative (not taken for another flag).
#[test]
fn oversized_images_are_refused_with_a_message() {
    for (width, cpu) in [
        ("100000", false),
        ("100000", true),
        ("0", false),
        ("-5", false),
    ] {
        let mut cmd = common::tpps_command();
        cmd.args([
            "render",
            "examples/tetrahedron.tpps",
            "-o",
            "/tmp/never.png",
            "--width",
            width,
            "--height",
            "100",
        ]);
        if cpu {
            cmd.arg("--cpu");
        }
        let out = cmd.output().unwrap();
        assert!(!out.status.success(), "--width {width}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let max = tpps::render::MAX_IMAGE_SIDE;
        assert!(
            stderr.contains(&format!("in 1..{max}, got `{width}`")),
            "--width {width}: {stderr}"
        );
    }
}

/// The outside fuzz campaign's inputs, each with what a user should get.
mod fuzz_campaign {
    use super::{common, end_to_end, gpu};
    use tpps::render::cpu::CpuRenderer;
    use tpps::render::{Camera, Progress, RenderOptions};

    /// The chain as a solid, M = (u + a{n-1}/10, v, w) (a chain may
    /// converge to a constant; the solid keeps its thickness).
    fn chain(n: usize, step: &str) -> String {
        let (lines, last) = super::chain(n, step);
        lines + &format!("M = (u + 0.1*{last}, v, w)\n")
    }

    /// How deep the brackets of a text nest.
    fn bracket_depth(text: &str) -> usize {
        let mut depth = 0usize;
        let mut deepest = 0;
        for c in text.chars() {
            match c {
                '(' => {
                    depth += 1;
                    deepest = deepest.max(depth);
                }
                ')' => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
        deepest
    }

    /// Compiles, and checks that every consumer reads the shaders and that
    /// no expression nests deeper than the bound, whatever the source's
    /// depth.
    fn shaders_are_read_back(source: &str) -> tpps::Compiled {
        let compiled =
            tpps::compile(source).unwrap_or_else(|d| panic!("{}", d.render("t", source, false)));
        end_to_end::shaders(&compiled).unwrap();
        let wgsl = compiled.wgsl().unwrap();
        // The skeleton's own code nests a few levels; generated code at most
        // the lowering's bound on top of a call.
        let deepest = bracket_depth(&wgsl);
        assert!(
            deepest <= tpps::shader::MAX_INLINE_DEPTH + 4,
            "brackets {deepest} deep"
        );
        compiled
    }

    #[test]
    fn long_chains_compile_without_overflowing_the_stack() {
        // 9,989 products of u aborted `compile`; like factors make it u^9990.
        let source = chain(9990, "a*u");
        let solid = common::solid(&source);
        let nodes = solid.graph().reachable(&solid.point()).len();
        assert!(nodes < 10, "u*u*…*u is u^9990, not {nodes} nodes");
        end_to_end::check(&source, Some(gpu())).unwrap();
        // A 300-deep chain of `sin` made `intersect` miss what is inside.
        end_to_end::check(&chain(300, "sin(a)"), Some(gpu())).unwrap();
        // Chains that collect into nothing shorter, 2,000 deep.
        for step in ["sqrt(a) + u", "1/(a + 2)", "a^u", "pow(a, v)"] {
            shaders_are_read_back(&chain(2000, step));
        }
    }

    #[test]
    fn long_sums_are_collected_and_nest_shallowly() {
        // 200 terms of u overran naga's parser; they are 200*u.
        let terms = |n: usize, t: &str| vec![t; n].join(" + ");
        let source = format!("M = ({}, v, w)\n", terms(200, "u"));
        let solid = common::solid(&source);
        let x = solid.point()[0];
        let mut graph = solid.graph().clone();
        let u = graph.param(tpps::expr::Param::U);
        let two_hundred_u = {
            let c = graph.constant(200.0);
            graph.mul(c, u)
        };
        assert_eq!(x, two_hundred_u, "u + … + u is 200*u");
        end_to_end::check(&source, Some(gpu())).unwrap();
        // 2,000 terms took 15.7 s and 3.4 GB on the GPU path.
        let start = std::time::Instant::now();
        end_to_end::check(&format!("M = ({}, v, w)\n", terms(2000, "u")), Some(gpu())).unwrap();
        assert!(
            start.elapsed() < std::time::Duration::from_secs(20),
            "{:?}",
            start.elapsed()
        );
        // A Bezier-like volume of 200 distinct terms: nothing to collect.
        let distinct: Vec<String> = (1..=200).map(|k| format!("u^{k}/{k}")).collect();
        shaders_are_read_back(&format!(
            "M = (u + 0.01*({}), v, w)\n",
            distinct.join(" + ")
        ));
    }

    #[test]
    fn values_past_f32_are_located_errors() {
        for source in [
            "M = (exp(100*u), v, w)",
            "M = (u^-32, v, w)",
            "param u in [0, 1e30]\nM = (u*u, v, w)",
            "M = (u*3e38, v, w)",
            "param v in [0, 1e20]\nM = (u*v, ~v + 0.01*w, w + 0.3*w)",
            "M = (u + 1e29, v, w)",
        ] {
            let diagnostics = tpps::compile(source)
                .err()
                .unwrap_or_else(|| panic!("{source} compiles"));
            let codes: Vec<&str> = diagnostics.iter().map(|d| d.code.as_str()).collect();
            assert_eq!(codes, ["E0024"], "{source}");
            let label = &diagnostics.iter().next().unwrap().labels[0];
            assert!(
                label.span.start > 0 || source.starts_with("M = "),
                "{source}: located at M"
            );
            assert!(
                source[label.span.clone()].starts_with('('),
                "{source}: points at M's value"
            );
        }
        // u^(2^132): its value is in f32, its derivative's 2^132 is not (the
        // GPU's Newton got NaN where the CPU's converged).
        let source = format!("param u in [-1, 1]\n{}", chain(133, "a*a"));
        let diagnostics = tpps::compile(&source).expect_err("refused");
        let d = diagnostics.iter().next().unwrap();
        assert_eq!(d.code.as_str(), "E0024");
        assert!(d.message.contains("derivatives"), "{}", d.message);
        // Too fine for f32 where it lies: refused with the reason.
        for (source, code) in [
            ("M = (1e10 + u, v, w)", "E0025"),
            ("param u in [20000000, 20000000.1]\nM = (u, v, w)", "E0025"),
        ] {
            let diagnostics = tpps::compile(source).err().unwrap();
            assert_eq!(
                diagnostics.iter().next().unwrap().code.as_str(),
                code,
                "{source}"
            );
        }
    }

    #[test]
    fn integer_powers_above_64_agree_on_gpu_and_cpu() {
        // ^66 went through WGSL's `pow`, undefined for a negative base.
        for source in [
            "M = (u, v, w + 0.01*(2*u - 1)^66)",
            "M = (u, v, w + 0.01*(2*u - 1)^67)",
        ] {
            let compiled = tpps::compile(source).unwrap();
            let camera = Camera::default_for(&compiled.solid, 120, 90);
            let options = RenderOptions::default();
            let on_gpu = gpu()
                .render(&compiled, &camera, &options, &Progress::hidden())
                .unwrap();
            let on_cpu =
                CpuRenderer::new(&compiled.solid).render(&camera, &options, &Progress::hidden());
            let background = options.style.background.map(tpps::render::to_byte);
            let differ = end_to_end::mask_differences(&on_gpu, &on_cpu, background);
            assert!(differ <= 10, "{source}: {differ} of 10800 pixels differ");
        }
    }

    #[test]
    fn intersect_finds_what_is_inside() {
        let file = std::env::temp_dir().join("tpps-acos-inside.tpps");
        std::fs::write(
            &file,
            "O2 = acos(w)\nM = (v, w, O2) + ((u, O2, 1.5) - (w, 4.6068, v))\n",
        )
        .unwrap();
        let out = common::tpps(&[
            "intersect",
            file.to_str().unwrap(),
            "--from",
            "3.445059,-1.268137,2.966541",
            "--to",
            "-1.951618,-4.676565,0.694255",
            "--json",
        ]);
        common::assert_succeeded(&out);
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let inside = json["inside"].as_array().unwrap();
        // M(0.888491, 0.243832, 0.942895) is the point at t = 0.6033.
        assert!(
            inside
                .iter()
                .any(|i| i[0].as_f64().unwrap() <= 0.6033 && 0.6033 <= i[1].as_f64().unwrap()),
            "{json}"
        );
    }

    #[test]
    fn a_closed_stdout_ends_quietly() {
        let commands: [&[&str]; 4] = [
            &["check", "examples/tetrahedron.tpps"],
            &[
                "intersect",
                "examples/tetrahedron.tpps",
                "--from",
                "-1,-1,-1",
                "--to",
                "9,9,9",
            ],
            &[
                "intersect",
                "examples/tetrahedron.tpps",
                "--from",
                "-1,-1,-1",
                "--to",
                "9,9,9",
                "--json",
            ],
            &["compile", "examples/tetrahedron.tpps"],
        ];
        for args in commands {
            let (reader, writer) = std::io::pipe().unwrap();
            drop(reader);
            let out = common::tpps_command()
                .args(args)
                .stdout(writer)
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(out.status.success(), "{args:?}: {:?} {stderr}", out.status);
            assert!(stderr.is_empty(), "{args:?}: {stderr}");
        }
    }

    /// Where stderr cannot be written (a full device; a pipe whose reader
    /// has gone), what a command says is lost but what it does is not: the
    /// file is written, and the exit code is the command's.
    #[test]
    fn a_closed_stderr_loses_only_the_words() {
        let dir = std::env::temp_dir().join(format!("tpps-stderr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("t.png");
        let stl = dir.join("t.stl");
        let (png_arg, stl_arg) = (png.to_str().unwrap(), stl.to_str().unwrap());
        let runs: [(&[&str], i32); 3] = [
            (
                &[
                    "render",
                    "examples/tetrahedron.tpps",
                    "-o",
                    png_arg,
                    "--width",
                    "32",
                    "--height",
                    "24",
                ],
                0,
            ),
            (&["export", "examples/tetrahedron.tpps", "-o", stl_arg], 0),
            (&["check", "tests/diagnostics/E0002-unknown-name.tpps"], 1),
        ];
        for (args, code) in runs {
            let full = std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap();
            let out = common::tpps_command()
                .args(args)
                .stderr(full)
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(code), "{args:?}");
        }
        assert!(tpps::render::Image::load_png(&png).is_ok(), "no picture");
        assert!(std::fs::metadata(&stl).unwrap().len() > 84, "no mesh");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `compile` writes what its output's extension names, refuses a
    /// `--target` that disagrees with it, and (as `render` and `export`)
    /// refuses a folder as the output before any work.
    #[test]
    fn outputs_are_named_for_what_they_hold() {
        let dir = std::env::temp_dir().join(format!("tpps-outputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let at = |name: &str| dir.join(name).to_str().unwrap().to_string();
        let compile = |args: &[&str]| {
            common::tpps(&[&["compile", "examples/tetrahedron.tpps"][..], args].concat())
        };
        common::assert_succeeded(&compile(&["-o", &at("t.spv")]));
        let spirv = std::fs::read(at("t.spv")).unwrap();
        assert_eq!(spirv[..4], 0x0723_0203u32.to_le_bytes(), "not SPIR-V");
        common::assert_succeeded(&compile(&["-o", &at("t.frag")]));
        let glsl = std::fs::read_to_string(at("t.frag")).unwrap();
        assert!(glsl.contains("#version"), "not GLSL");
        let out = compile(&["--target", "glsl", "-o", &at("u.spv")]);
        assert_eq!(out.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("names a SPIR-V file, but --target glsl writes GLSL"),
            "{stderr}"
        );
        assert!(!dir.join("u.spv").exists());
        let folders = ["f.wgsl", "f.png", "f.stl"].map(|name| {
            std::fs::create_dir_all(dir.join(name)).unwrap();
            at(name)
        });
        for (command, folder) in ["compile", "render", "export"].iter().zip(&folders) {
            let args = [command, "examples/tetrahedron.tpps", "-o", folder];
            let out = common::tpps(&args);
            assert_eq!(out.status.code(), Some(1), "{args:?}");
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(stderr.contains("it is a folder"), "{args:?}: {stderr}");
            assert!(
                !stderr.contains("exact method"),
                "{args:?}: worked first: {stderr}"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `--pipeline` picks how the GPU draws: given alone it draws on the
    /// GPU (the automatic choice takes the CPU beside a software GPU), and
    /// beside `--cpu` it is refused.
    #[test]
    fn a_pipeline_asked_for_draws_on_the_gpu() {
        let out_png =
            std::env::temp_dir().join(format!("tpps-pipeline-{}.png", std::process::id()));
        let png = out_png.to_str().unwrap();
        let size = ["--width", "40", "--height", "30"];
        let render = |flags: &[&str]| {
            common::tpps(
                &[
                    &["render", "examples/tetrahedron.tpps", "-o", png][..],
                    flags,
                    &size,
                ]
                .concat(),
            )
        };
        let out = render(&["--pipeline", "proxies"]);
        common::assert_succeeded(&out);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("on the GPU"), "{stderr}");
        let out = render(&["--pipeline", "proxies", "--cpu"]);
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("cannot be used with") && stderr.contains("--cpu"),
            "{stderr}"
        );
        std::fs::remove_file(&out_png).unwrap();
    }

    /// A solid that reaches infinity (`w/(w - 0.5)`) checks with W0003;
    /// `measure` and `export` refuse it (their numbers and mesh would look
    /// like a cube's), naming why.
    #[test]
    fn an_unbounded_solid_is_not_measured_or_exported() {
        let file = "tests/diagnostics/W0003-unbounded.tpps";
        let stl = std::env::temp_dir().join(format!("tpps-unbounded-{}.stl", std::process::id()));
        for args in [
            vec!["measure", file],
            vec!["export", file, "-o", stl.to_str().unwrap()],
        ] {
            let out = common::tpps(&args);
            assert_eq!(out.status.code(), Some(1), "{args:?}");
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(
                stderr.contains("warning[W0003]")
                    && stderr.contains("the solid is unbounded (W0003 above)"),
                "{args:?}: {stderr}"
            );
        }
        assert!(!stl.exists(), "a mesh written");
    }

    #[test]
    fn invalid_utf8_gets_its_code_from_every_command() {
        for command in ["check", "compile", "render"] {
            let mut args = vec![command, "tests/diagnostics/E0026-invalid-utf8.tpps"];
            if command == "render" {
                args.extend(["-o", "/tmp/tpps-never.png"]);
            }
            let out = common::tpps(&args);
            assert_eq!(out.status.code(), Some(1), "{command}");
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(
                stderr.contains("error[E0026]") && stderr.contains("E0026-invalid-utf8.tpps:2:6"),
                "{command}: {stderr}"
            );
        }
    }
}
