//! The compiled shaders: snapshots of the generated code, independent
//! validation of every backend's output, and an IR-level check that the
//! generated functions compute what the symbolic core computes.

use crate::common;

use tpps::solid::FaceId;
use tpps::{Method, Stage};

const METHODS: [Method; 2] = [Method::Exact, Method::Paper];

use common::compiled;

/// The solid-specific part of a WGSL module: the baked constants and the
/// generated face functions, and a folded solid's fold cells and function
/// (the skeleton around them has its own snapshot).
fn generated_part(wgsl: &str) -> String {
    let mut out = String::new();
    for line in wgsl.lines() {
        let baked = ["U_", "V_", "W_", "CENTER_", "RADIUS", "FACE_", "FOLD_CELL"];
        if line.starts_with("const ") && baked.iter().any(|b| line[6..].starts_with(b)) {
            out.push_str(line);
            out.push('\n');
        }
    }
    let mut rest = wgsl;
    while let Some(start) = rest.find("\nfn f") {
        let body = &rest[start + 1..];
        let end = body.find("\n}\n").expect("function ends") + 3;
        let generated = body.starts_with("fn fold_eval(")
            || body.strip_prefix("fn face_").is_some_and(|name| {
                name.trim_start_matches("point_")
                    .starts_with(|c: char| c.is_ascii_digit())
            });
        if generated {
            out.push('\n');
            out.push_str(&body[..end]);
        }
        rest = &body[end..];
    }
    out
}

#[test]
fn generated_wgsl_snapshots() {
    for (name, source) in common::examples() {
        for method in METHODS {
            let c = compiled(&name, &source, method);
            let wgsl = c.wgsl().unwrap();
            let part = generated_part(&wgsl);
            // The exact method's M and partials, one per face a ray meets
            // (no seam, no face without area); the paper's M alone, one per
            // face (it solves all six).
            let faces = match method {
                Method::Exact => c
                    .plan()
                    .surfaces
                    .iter()
                    .filter(|s| s.kind.is_boundary())
                    .count(),
                Method::Paper => 6,
            };
            assert_eq!(
                part.matches("\nfn face_").count(),
                faces,
                "{name}: the face functions"
            );
            insta::assert_snapshot!(format!("{name}-{method:?}").to_lowercase(), part);
        }
    }
}

#[test]
fn whole_module_snapshot() {
    let source = std::fs::read_to_string(common::root().join("examples/tetrahedron.tpps")).unwrap();
    insta::assert_snapshot!(
        "tetrahedron-module",
        compiled("tetrahedron", &source, Method::Exact)
            .wgsl()
            .unwrap()
    );
}

#[test]
fn every_backend_writes_every_example() {
    for (name, source) in common::examples() {
        for method in METHODS {
            let c = compiled(&name, &source, method);
            for (what, result) in [
                ("msl", c.msl()),
                ("hlsl", c.hlsl()),
                ("glsl vertex", c.glsl(Stage::Vertex, false)),
                ("glsl-es fragment", c.glsl(Stage::Fragment, true)),
            ] {
                let text = result.unwrap_or_else(|e| panic!("{name} {method:?} {what}: {e}"));
                assert!(
                    text.contains("main"),
                    "{name} {method:?} {what} has an entry point"
                );
            }
        }
    }
}

#[test]
fn spirv_passes_spirv_val() {
    let dir = tempdir("spirv");
    for (name, source) in common::examples() {
        for method in METHODS {
            let words = compiled(&name, &source, method).spirv().unwrap();
            let path = dir.join(format!("{name}-{method:?}.spv"));
            std::fs::write(
                &path,
                words
                    .iter()
                    .flat_map(|w| w.to_le_bytes())
                    .collect::<Vec<u8>>(),
            )
            .unwrap();
            let out = common::run_tool("spirv-val", &[path.as_os_str()]);
            assert!(
                out.status.success(),
                "{name} {method:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

#[test]
fn glsl_passes_glslang() {
    let dir = tempdir("glsl");
    for (name, source) in common::examples() {
        for method in METHODS {
            let c = compiled(&name, &source, method);
            for es in [false, true] {
                let stages = [
                    (Stage::Vertex, "vert"),
                    (Stage::Fragment, "frag"),
                    (Stage::Embedded, "frag"),
                ];
                for (stage, ext) in stages {
                    let text = c.glsl(stage, es).unwrap();
                    let path = dir.join(format!("{name}-{method:?}-{es}-{stage:?}.{ext}"));
                    std::fs::write(&path, text).unwrap();
                    let out = common::run_tool("glslangValidator", &[path.as_os_str()]);
                    assert!(
                        out.status.success(),
                        "{name} {method:?} es={es} {ext}: {}",
                        String::from_utf8_lossy(&out.stdout)
                    );
                }
            }
        }
    }
}

/// glslang's HLSL front end compiles every entry point of every example's
/// HLSL. Its linker wrongly calls a function recursive when a `static
/// const` is initialised by it (KhronosGroup/glslang#1216, open; naga
/// builds composite constants so): that error alone is let through, after
/// every function has been parsed and type-checked.
#[test]
fn hlsl_passes_glslang() {
    let dir = tempdir("hlsl");
    for (name, source) in common::examples() {
        for method in METHODS {
            let text = compiled(&name, &source, method).hlsl().unwrap();
            let path = dir.join(format!("{name}-{method:?}.hlsl"));
            std::fs::write(&path, text).unwrap();
            for (stage, entry) in [
                ("vert", "vs_main"),
                ("frag", "fs_main"),
                ("frag", "fs_embed"),
            ] {
                let args = ["-D", "-V", "-S", stage, "-e", entry, "-o"];
                let spv = dir.join(format!("{name}-{method:?}-{entry}.spv"));
                let mut all: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
                all.extend([spv.as_os_str(), path.as_os_str()]);
                let out = common::run_tool("glslangValidator", &all);
                let report = String::from_utf8_lossy(&out.stdout);
                let errors: Vec<&str> = report.lines().filter(|l| l.starts_with("ERROR")).collect();
                let only_1216 = !errors.is_empty()
                    && errors
                        .iter()
                        .all(|l| l.contains("Linking") && l.contains("Recursion detected"))
                    && report.lines().filter(|l| l.contains(" calling ")).all(|l| {
                        let (callee, caller) = l.trim().split_once(" calling ").unwrap();
                        callee.trim_end_matches(';') == caller.trim_end_matches(';')
                    });
                assert!(
                    out.status.success() || only_1216,
                    "{name} {method:?} {entry}: {report}"
                );
            }
        }
    }
}

/// Every generated file states its interface; the MSL binds the uniform to
/// a real buffer slot, not naga's placeholder for a missing binding map.
#[test]
fn generated_files_state_their_interface() {
    let source = std::fs::read_to_string(common::root().join("examples/ball.tpps")).unwrap();
    let c = compiled("ball", &source, Method::Exact);
    let msl = c.msl().unwrap();
    assert!(msl.contains("constant Camera& view [[buffer(0)]]"), "{msl}");
    assert!(
        msl.contains("constant Embedding& embedding [[buffer(1)]]"),
        "{msl}"
    );
    assert!(!msl.contains("fake"), "a placeholder binding is left");
    for (what, text) in [
        ("wgsl", c.wgsl().unwrap()),
        ("msl", msl),
        ("hlsl", c.hlsl().unwrap()),
        ("glsl", c.glsl(Stage::Fragment, false).unwrap()),
    ] {
        // (GLSL's `#version` line comes first.)
        assert!(
            text.contains("\n// Generated by tpps") || text.starts_with("// Generated by tpps"),
            "{what}"
        );
        for field in ["eye", "key_light", "mode", "vs_main", "fs_main"] {
            assert!(text.contains(field), "{what}: {field}");
        }
        assert!(
            text.contains("w: focal length"),
            "{what} says what .w carries"
        );
    }
}

/// SPIR-V words are the same however tpps was built (the writer flags are
/// explicit), so a golden file checked into `tests/golden/` stays valid.
/// Regenerate on purpose with `TPPS_UPDATE_GOLDEN=1 cargo test`.
#[test]
fn golden_spirv() {
    let source = std::fs::read_to_string(common::root().join("examples/tetrahedron.tpps")).unwrap();
    let words = compiled("tetrahedron", &source, Method::Exact)
        .spirv()
        .unwrap();
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let golden = common::root().join("tests/golden/tetrahedron-exact.spv");
    if std::env::var_os("TPPS_UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(golden.parent().unwrap()).unwrap();
        std::fs::write(&golden, &bytes).unwrap();
    }
    let expected = std::fs::read(&golden).expect("golden SPIR-V exists");
    assert!(
        bytes == expected,
        "SPIR-V differs from {}",
        golden.display()
    );
    // No debug instructions (OpSource = 3, OpString = 7, OpLine = 8).
    let mut i = 5;
    while i < words.len() {
        let (count, opcode) = ((words[i] >> 16) as usize, words[i] & 0xffff);
        assert!(
            ![3, 7, 8].contains(&opcode),
            "debug opcode {opcode} in SPIR-V"
        );
        i += count.max(1);
    }
}

/// Evaluating the generated IR gives the M and partials of the symbolic core.
#[test]
fn generated_functions_compute_the_symbolic_values() {
    let mut sources = common::examples();
    // A solid that uses every operation of the language.
    sources.push((
        "all-operations".to_string(),
        "A = (1, 2, 3)\nB = (-1, 0.5, 2)\n\
         s = sqrt(1 + u*v) + exp(u*w)/3 - ln(1 + w) + sin(u)*cos(v) + tan(0.3*w)\n\
         r = asin(0.5*u) + acos(0.4*v) + atan(u - w) + abs(v - 0.5) + atan2(u + 0.1, v + 0.2)\n\
         q = pow(1 + u, v) + (u - 2)^3 + (1 + v)^-2 + ~u^2 + -w^2\n\
         M = A*~u + B*u + (s, r, q)*w - (s, r, q)*w + (u*s, v*r, w*q)*0.1"
            .to_string(),
    ));
    for (name, source) in sources {
        let c = compiled(&name, &source, Method::Exact);
        let solid = &c.solid;
        for (k, &id) in FaceId::ALL.iter().enumerate() {
            let face = solid.face(id);
            let function = c
                .naga_module()
                .functions
                .iter()
                .find(|(_, f)| f.name.as_deref() == Some(format!("face_{k}").as_str()))
                .map(|(_, f)| f);
            // A seam or a face without area is never evaluated: the shader
            // has no function for it.
            let boundary = c.plan().surfaces[k].kind.is_boundary();
            assert_eq!(function.is_some(), boundary, "{name}: face {k}");
            let Some(function) = function else {
                continue;
            };
            let [pa, pb] = id.free();
            for (sa, sb) in [(0.13, 0.71), (0.5, 0.5), (0.87, 0.29), (0.02, 0.98)] {
                let a = solid.ranges()[pa as usize].lerp(sa);
                let b = solid.ranges()[pb as usize].lerp(sb);
                let ir = common::ir_eval::eval_function(function, &[a as f32, b as f32]);
                let mut params = [0.0; 3];
                params[id.fixed as usize] = solid.face_value(id);
                params[pa as usize] = a;
                params[pb as usize] = b;
                let exact = tpps::expr::Tape::new(solid.graph(), &face.outputs()).eval(params);
                for (i, (x, y)) in ir.iter().zip(&exact).enumerate() {
                    let tolerance = 1e-4 * (1.0 + y.abs());
                    assert!(
                        (*x as f64 - y).abs() <= tolerance,
                        "{name} face {k} output {i} at ({a}, {b}): IR {x}, symbolic {y}"
                    );
                }
            }
        }
        // Sections: M and its three partials inside the solid.
        let variant = tpps::Variant {
            method: Method::Exact,
            section: true,
        };
        let sectioned = tpps::compile_variant(&source, variant).unwrap();
        let function = sectioned
            .naga_module()
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some("solid_eval"))
            .map(|(_, f)| f)
            .expect("generated solid_eval");
        let tape = tpps::expr::Tape::new(solid.graph(), &solid.point_and_jacobian());
        for s in [[0.13, 0.71, 0.4], [0.5, 0.5, 0.5], [0.87, 0.29, 0.93]] {
            let at = [0, 1, 2].map(|k| solid.ranges()[k].lerp(s[k]));
            let ir = common::ir_eval::eval_function(function, &at.map(|x| x as f32));
            for (i, (x, y)) in ir.iter().zip(tape.eval(at)).enumerate() {
                let tolerance = 1e-4 * (1.0 + y.abs());
                assert!(
                    (*x as f64 - y).abs() <= tolerance,
                    "{name} solid_eval output {i} at {at:?}: IR {x}, symbolic {y}"
                );
            }
        }
    }
}

fn tempdir(what: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tpps-test-{what}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
