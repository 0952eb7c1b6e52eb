//! The end-to-end invariant: what a user does with tpps's output must work
//! for every program tpps accepts. Shared by the proptests
//! (`tests/integration/robustness.rs`) and the fuzz target (`fuzz/`, which includes this
//! file by path), so both hold the same contract:
//!
//! - a program with errors gets diagnostics whose labels lie in the source;
//! - an accepted one compiles to WGSL that naga's front end parses and
//!   validates again, SPIR-V that `spirv-val` passes, GLSL (both stages)
//!   that `glslangValidator` passes;
//! - a tiny CPU render finishes within [`CPU_RENDER_TIME`] and
//!   [`PEAK_MEMORY`], and the GPU's picture agrees with it;
//! - `intersect`'s hits lie on M, and the midpoint of every part it calls
//!   inside has parameters in range that M maps onto it;
//! - meshing returns.

use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use tpps::geom::DVec3;
use tpps::intersect::Intersector;
use tpps::render::cpu::CpuRenderer;
use tpps::render::gpu::GpuRenderer;
use tpps::render::{Camera, Image, Progress, RenderOptions};

/// Size of the tiny renders.
const WIDTH: u32 = 16;
const HEIGHT: u32 = 12;
/// The most a tiny CPU render may take (dev profile, one core busy with
/// the GPU's software rasteriser beside it).
pub const CPU_RENDER_TIME: Duration = Duration::from_secs(20);
/// The process's peak resident memory may not pass this. It is the whole
/// process's (the test harness runs tests in threads, and lavapipe compiles
/// a large shader in a few GiB), so it bounds blow-ups, not one render; the
/// fuzz target runs one input at a time under libFuzzer's own RSS limit.
pub const PEAK_MEMORY: u64 = 8 << 30;
/// Pixels (of 192) whose hit or miss may differ between GPU and CPU: f32
/// against f64 on a silhouette passing through a pixel's centre.
const MASK_DIFFERENCES: usize = 4;

/// Checks `source` end to end; the first broken promise as text.
pub fn check(source: &str, gpu: Option<&GpuRenderer>) -> Result<(), String> {
    let compiled = match std::panic::catch_unwind(|| tpps::compile(source)) {
        Err(_) => return Err("compiling panics".into()),
        Ok(Err(diagnostics)) => {
            if !diagnostics.has_errors() {
                return Err("refused without an error".into());
            }
            for d in diagnostics.iter() {
                if d.labels.iter().any(|l| l.span.end > source.len()) {
                    return Err(format!("{} labels past the source", d.code.as_str()));
                }
            }
            let _ = diagnostics.render("fuzz.tpps", source, false);
            return Ok(());
        }
        Ok(Ok(compiled)) => compiled,
    };
    shaders(&compiled)?;
    let options = RenderOptions::default();
    let camera = Camera::default_for(&compiled.solid, WIDTH, HEIGHT);
    let start = Instant::now();
    let on_cpu = CpuRenderer::new(&compiled.solid).render(&camera, &options, &Progress::hidden());
    let took = start.elapsed();
    if took > CPU_RENDER_TIME {
        return Err(format!("the tiny CPU render took {took:?}"));
    }
    if let Some(peak) = peak_memory().filter(|&p| p > PEAK_MEMORY) {
        return Err(format!("the peak memory reached {} MiB", peak >> 20));
    }
    if let Some(gpu) = gpu {
        let on_gpu = gpu
            .render(&compiled, &camera, &options, &Progress::hidden())
            .map_err(|e| format!("the GPU render failed: {e}"))?;
        let background = options.style.background.map(tpps::render::to_byte);
        let differ = mask_differences(&on_gpu, &on_cpu, background);
        if differ > MASK_DIFFERENCES {
            return Err(format!("GPU and CPU disagree on {differ} pixels' hits"));
        }
    }
    intersections(&compiled.solid)?;
    // A mesh or a message, never a panic.
    let _mesh = std::panic::catch_unwind(|| tpps::mesh::tessellate(&compiled.solid, 8))
        .map_err(|_| "meshing panics".to_string())?;
    Ok(())
}

/// Every target written, and each read back by its own consumer.
pub fn shaders(compiled: &tpps::Compiled) -> Result<(), String> {
    let wgsl = compiled.wgsl().map_err(|e| e.to_string())?;
    let module = naga::front::wgsl::parse_str(&wgsl)
        .map_err(|e| format!("naga's front end refuses the WGSL: {e}"))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| format!("the parsed WGSL does not validate: {}", e.as_inner()))?;
    let words = compiled.spirv().map_err(|e| e.to_string())?;
    let spv = scratch_file("spv");
    std::fs::write(&spv, little_endian(&words)).map_err(|e| e.to_string())?;
    tool("spirv-val", &[spv.as_os_str()])?;
    for (stage, flag) in [
        (tpps::Stage::Vertex, "vert"),
        (tpps::Stage::Fragment, "frag"),
    ] {
        let glsl = compiled.glsl(stage, false).map_err(|e| e.to_string())?;
        let file = scratch_file(flag);
        std::fs::write(&file, glsl).map_err(|e| e.to_string())?;
        tool(
            "glslangValidator",
            &["-S".as_ref(), flag.as_ref(), file.as_os_str()],
        )?;
    }
    Ok(())
}

/// A segment through the solid's bounding sphere, off its axes: every hit on
/// M, every inside part's ends among the crossings and its midpoint the
/// image of parameters in range.
fn intersections(solid: &tpps::solid::Solid) -> Result<(), String> {
    let bounds = solid.bounds();
    let (c, r) = (bounds.center, bounds.radius);
    let offset = DVec3::new(0.83, 0.47, 0.31) * 2.0 * r;
    let p = c + offset + 0.013 * r;
    let q = c - offset;
    let intersector = Intersector::new(solid);
    let result = intersector.intersect(p, q);
    let tape = solid.point_tape();
    let scale = 1.0 + r + c.abs().max_element();
    let off_m = |params: [f64; 3], x: DVec3| DVec3::from_slice(&tape.eval(params)).distance(x);
    let on_segment = |t: f64| p.lerp(q, t);
    for hit in result.hits() {
        let d = off_m(hit.params, on_segment(hit.t));
        if d.is_nan() || d > 1e-6 * scale {
            return Err(format!("a hit at t = {} lies {d:e} off M", hit.t));
        }
    }
    // Every end of an inside part within the segment is a crossing listed:
    // a hit, a fold's or an edge's.
    let crossings: Vec<f64> = result
        .hits()
        .map(|h| h.t)
        .chain(result.folds.iter().chain(&result.edges).map(|f| f.t))
        .collect();
    for &end in result.inside.iter().flatten() {
        let interior = end > 1e-12 && end < 1.0 - 1e-12;
        if interior && !crossings.iter().any(|t| (t - end).abs() <= 1e-9) {
            return Err(format!(
                "inside ends at t = {end}, no hit there ({crossings:?})"
            ));
        }
    }
    let ranges = solid.ranges();
    for [a, b] in &result.inside {
        let x = on_segment(0.5 * (a + b));
        let Some(params) = intersector.preimage(x) else {
            return Err(format!("inside [{a}, {b}] has no preimage at its midpoint"));
        };
        let in_range = (0..3).all(|k| ranges[k].lo <= params[k] && params[k] <= ranges[k].hi);
        let d = off_m(params, x);
        if !in_range || d.is_nan() || d > 1e-6 * scale {
            return Err(format!(
                "inside [{a}, {b}]: its preimage {params:?} is off ({d:e})"
            ));
        }
    }
    Ok(())
}

/// Pixels that are background in one image and not in the other.
pub fn mask_differences(a: &Image, b: &Image, background: [u8; 3]) -> usize {
    a.rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .filter(|(x, y)| (x[..3] == background) != (y[..3] == background))
        .count()
}

/// The process's peak resident memory in bytes (Linux), if known.
fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib << 10)
}

fn little_endian(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

/// A fresh file name in the temporary folder, one per call (the proptests
/// run in threads).
pub fn scratch_file(extension: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("tpps-e2e-{}-{n}.{extension}", std::process::id()))
}

/// Runs a validator on scratch files, then removes them; a missing tool is a
/// failure (`.ci/run` installs them).
fn tool(name: &str, args: &[&std::ffi::OsStr]) -> Result<(), String> {
    let out = Command::new(name)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run `{name}` ({e}); install spirv-tools and glslang-tools"))?;
    for a in args.iter().filter(|a| std::path::Path::new(a).is_file()) {
        let _ = std::fs::remove_file(a);
    }
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{name} refuses the output: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}
