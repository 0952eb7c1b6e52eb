//! The `tpps` command line: it only wires the library's stages together.

use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tpps::diagnostic::Diagnostics;
use tpps::intersect::{Intersector, V3};
use tpps::solid::FaceId;

#[derive(Parser)]
#[command(
    name = "tpps",
    version,
    about = "Point-calculus solids to GPU shaders and pictures"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a solid file and print its diagnostics.
    Check {
        file: PathBuf,
        /// Fail (exit 1) on warnings too.
        #[arg(long)]
        deny_warnings: bool,
        /// Print expression-graph node counts (M, M with derivatives, faces).
        #[arg(long)]
        stats: bool,
    },
    /// Intersect the segment FROM→TO with the solid (the paper's experiment).
    Intersect {
        file: PathBuf,
        /// Segment start P, as X,Y,Z.
        #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
        from: V3,
        /// Segment end Q, as X,Y,Z.
        #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
        to: V3,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// Parses `X,Y,Z` (components may be negative).
fn parse_vec3(s: &str) -> Result<V3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y, z] = parts.as_slice() else {
        return Err(format!("expected X,Y,Z with three numbers, got `{s}`"));
    };
    let num = |t: &str| {
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{t}` is not a finite number"))
    };
    Ok([num(x)?, num(y)?, num(z)?])
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check {
            file,
            deny_warnings,
            stats,
        } => check(&file, deny_warnings, stats),
        Command::Intersect {
            file,
            from,
            to,
            json,
        } => intersect(&file, from, to, json),
    };
    match result {
        Ok(code) => code,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// A source file that was read, for diagnostics to point into.
struct Source {
    name: String,
    text: String,
}

fn read(path: &Path) -> Result<Source, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    Ok(Source {
        name: path.display().to_string(),
        text,
    })
}

fn print_diagnostics(source: &Source, diagnostics: &Diagnostics) {
    if !diagnostics.is_empty() {
        let color = std::io::stderr().is_terminal();
        eprint!("{}", diagnostics.render(&source.name, &source.text, color));
    }
}

/// Checks a file, printing its diagnostics; the solid only when it has no errors.
fn load(source: &Source) -> Option<tpps::Checked> {
    match tpps::check_source(&source.text) {
        Ok(checked) => {
            print_diagnostics(source, &checked.warnings);
            Some(checked)
        }
        Err(diagnostics) => {
            print_diagnostics(source, &diagnostics);
            let n = diagnostics.error_count();
            eprintln!(
                "{}: {n} error{}, not compiled",
                source.name,
                if n == 1 { "" } else { "s" }
            );
            None
        }
    }
}

fn check(path: &Path, deny_warnings: bool, stats: bool) -> Result<ExitCode, String> {
    let source = read(path)?;
    let Some(mut checked) = load(&source) else {
        return Ok(ExitCode::FAILURE);
    };
    let warnings = checked.warnings.warning_count();
    println!(
        "{}: ok, {warnings} warning{}",
        source.name,
        if warnings == 1 { "" } else { "s" }
    );
    if stats {
        let s = checked.solid.stats();
        println!(
            "nodes: M {}, M with ∂/∂u ∂/∂v ∂/∂w {}",
            s.m_nodes, s.with_derivatives
        );
        for (face, n) in FaceId::ALL.iter().zip(&s.face_nodes) {
            let name = checked.solid.face_name(*face);
            println!("nodes: face {name} with both partials {n}");
        }
    }
    Ok(if deny_warnings && warnings > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn intersect(path: &Path, from: V3, to: V3, json: bool) -> Result<ExitCode, String> {
    let source = read(path)?;
    let Some(checked) = load(&source) else {
        return Ok(ExitCode::FAILURE);
    };
    let intersector = Intersector::new(&checked.solid);
    let result = intersector.intersect(from, to);
    let face_name = |id: FaceId| checked.solid.face_name(id);
    if json {
        let hits: Vec<_> = result
            .hits()
            .map(|r| {
                serde_json::json!({
                    "face": face_name(r.face),
                    "u": r.params[0], "v": r.params[1], "w": r.params[2], "t": r.t,
                })
            })
            .collect();
        let out = serde_json::json!({ "hits": hits, "inside": result.inside });
        println!("{out}");
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{:<8} {:>12} {:>12} {:>12} {:>12}",
        "face", "u", "v", "w", "t"
    );
    for face in FaceId::ALL {
        let name = face_name(face);
        let mut any = false;
        for r in result.roots.iter().filter(|r| r.face == face) {
            any = true;
            let [u, v, w] = r.params;
            let status = if r.in_range {
                "hit"
            } else {
                "outside the ranges"
            };
            println!(
                "{name:<8} {u:>12.6} {v:>12.6} {w:>12.6} {:>12.6}  {status}",
                r.t
            );
        }
        if !any {
            println!("{name:<8} no solution");
        }
    }
    if result.inside.is_empty() {
        println!("inside: none (the segment misses the solid)");
    }
    for [a, b] in &result.inside {
        println!("inside: t in [{a:.6}, {b:.6}]");
    }
    Ok(ExitCode::SUCCESS)
}
