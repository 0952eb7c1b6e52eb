//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every solid in `examples/`, as (file stem, source), sorted by name.
pub fn examples() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir(root().join("examples"))
        .expect("examples/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "tpps"))
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).expect("readable example"))
        })
        .collect();
    out.sort();
    out
}

/// The GPU renderer (lavapipe in CI), made once for the whole test binary.
pub fn gpu() -> &'static tpps::render::gpu::GpuRenderer {
    static GPU: std::sync::OnceLock<tpps::render::gpu::GpuRenderer> = std::sync::OnceLock::new();
    GPU.get_or_init(|| {
        tpps::render::gpu::GpuRenderer::new()
            .expect("a GPU adapter (CI installs lavapipe, mesa-vulkan-drivers)")
    })
}

/// Compiles a source with a method, or fails with its diagnostics.
pub fn compiled(name: &str, source: &str, method: tpps::Method) -> tpps::Compiled {
    tpps::compile_with(source, method)
        .unwrap_or_else(|d| panic!("{name}: {}", d.render(name, source, false)))
}

pub fn solid(source: &str) -> tpps::solid::Solid {
    match tpps::check_source(source) {
        Ok(c) => c.solid,
        Err(d) => panic!("{}", d.render("test", source, false)),
    }
}

pub mod end_to_end;
pub mod face_free;
pub mod ir_eval;

/// The `tpps` binary as a command to run in the project root: every test
/// that runs the binary starts here (its streams, environment and
/// arguments are the test's to set).
pub fn tpps_command() -> std::process::Command {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_tpps"));
    command.current_dir(root());
    command
}

/// Runs the `tpps` binary in the project root.
pub fn tpps(args: &[&str]) -> std::process::Output {
    tpps_command()
        .args(args)
        .output()
        .expect("the tpps binary runs")
}

/// Fails, with the command's stderr, unless it exited with success.
#[track_caller]
pub fn assert_succeeded(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs an external validator on a file; a missing tool is a failure, not a
/// skip (`.ci/run` installs them).
pub fn run_tool(tool: &str, args: &[&std::ffi::OsStr]) -> std::process::Output {
    std::process::Command::new(tool)
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `{tool}` ({e}); install spirv-tools and glslang-tools")
        })
}

/// Each solid of `scene` compiled for `variant`, with its colour: what a
/// scene renderer takes.
pub fn compiled_solids(
    scene: &tpps::Scene,
    variant: tpps::Variant,
) -> Vec<(tpps::Compiled, Option<[f64; 3]>)> {
    scene
        .solids
        .iter()
        .map(|named| {
            let checked = tpps::Checked {
                solid: named.solid.clone(),
                warnings: Default::default(),
            };
            let compiled = tpps::compile_checked(checked, variant).unwrap();
            (compiled, named.color)
        })
        .collect()
}
