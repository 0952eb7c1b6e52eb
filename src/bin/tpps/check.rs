//! `tpps check`.

use crate::report::load;
use crate::Failure;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tpps::solid::FaceId;
use tpps::stderr_line;

/// Checks every file; fails if any has errors (or, denied, warnings). A
/// file that cannot be read is said and the others still checked.
pub(crate) fn check(
    paths: &[PathBuf],
    deny_warnings: bool,
    stats: bool,
) -> Result<ExitCode, Failure> {
    let mut failed = false;
    for path in paths {
        match check_one(path, deny_warnings, stats) {
            Ok(code) => failed |= code != ExitCode::SUCCESS,
            Err(message) => {
                stderr_line!("error: {message}");
                failed = true;
            }
        }
    }
    Ok(if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn check_one(path: &Path, deny_warnings: bool, stats: bool) -> Result<ExitCode, Failure> {
    let Some((source, scene)) = load(path)? else {
        return Ok(ExitCode::FAILURE);
    };
    let warnings = scene.warnings.warning_count();
    let counted = format!("{warnings} warning{}", if warnings == 1 { "" } else { "s" });
    let denied = deny_warnings && warnings > 0;
    if denied {
        outln!(
            "{}: failed, {counted} (denied by --deny-warnings)",
            source.name
        )?;
    } else {
        outln!("{}: ok, {counted}", source.name)?;
    }
    if stats {
        outln!("solids: {}", scene.solids.len())?;
        let shapes = scene.shapes();
        let shape_of: std::collections::HashMap<usize, &tpps::shapes::Shape> = shapes
            .iter()
            .flat_map(|shape| shape.instances.iter().map(move |i| (i.solid, shape)))
            .collect();
        if scene.has_blocks() {
            outln!(
                "shapes: {} (solids that are one solid moved, turned or scaled share one)",
                shapes.len()
            )?;
        }
        for (k, named) in scene.solids.iter().enumerate() {
            if scene.has_blocks() {
                let template = shape_of[&k].template;
                match template == k {
                    true => outln!("solid {}:", named.name)?,
                    false => outln!(
                        "solid {}: the shape of {}, placed",
                        named.name,
                        scene.solids[template].name
                    )?,
                }
            }
            print_stats(&named.solid)?;
        }
    }
    Ok(if denied {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// What `check --stats` says of one solid: node counts, det J.
fn print_stats(solid: &tpps::solid::Solid) -> Result<(), String> {
    let s = solid.stats();
    outln!(
        "nodes: M {}, M with ∂/∂u ∂/∂v ∂/∂w {}",
        s.m_nodes,
        s.with_derivatives
    )?;
    for (face, n) in FaceId::ALL.iter().zip(&s.face_nodes) {
        let name = solid.face_name(*face);
        outln!("nodes: face {name} with both partials {n}")?;
    }
    let folds = solid.folds();
    let sampled = folds
        .sampled
        .map_or("no finite sample".to_string(), |(lo, hi)| {
            format!("[{lo:.6e}, {hi:.6e}] at the samples")
        });
    outln!(
        "det J: {sampled}, within [{:.6e}, {:.6e}] (intervals); sign undecided on {:.2}% of the box; {}",
        folds.bound.lo,
        folds.bound.hi,
        100.0 * folds.undecided,
        if folds.fold.is_some() { "folds" } else { "no fold found" }
    )?;
    Ok(())
}
