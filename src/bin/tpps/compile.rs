//! `tpps compile`.

use crate::args::{StageArg, TargetArg};
use crate::output::{writable, write_output};
use crate::report::{load, only, report_errors, Report, Source};
use crate::Failure;
use clap::ValueEnum;
use std::path::Path;
use std::process::ExitCode;
use tpps::geom::DVec3;
use tpps::render::camera::View;
use tpps::render::section::Plane;
use tpps::render::{self, RenderOptions};
use tpps::solid::FaceId;
use tpps::stderr_line;
use tpps::{ExportError, Method, Stage, Target, Variant};

pub(crate) fn compile(
    (path, pick): (&Path, Option<&str>),
    target: Option<TargetArg>,
    method: Method,
    stage: Option<StageArg>,
    (output, trees): (Option<&Path>, Option<&Path>),
    stats: bool,
    (up, section): (Option<DVec3>, Option<Plane>),
) -> Result<ExitCode, Failure> {
    let target = TargetArg::resolve(target, output)?;
    if let Some(output) = output {
        writable(output)?;
    }
    if let Some(trees) = trees {
        if matches!(target, Target::ShaderToy | Target::Html) {
            return Err(
                "--trees writes the buffer a shader binds; --target shadertoy and html hold the trees themselves"
                    .to_string()
                    .into(),
            );
        }
        writable(trees)?;
    }
    let glsl = matches!(target, Target::Glsl | Target::GlslEs);
    if stage.is_some() && !glsl {
        return Err(
            "--stage picks the GLSL stage (one per file); this target holds both"
                .to_string()
                .into(),
        );
    }
    let stage = glsl_stage(stage, output)?;
    let orbits = matches!(target, Target::ShaderToy | Target::Html);
    if up.is_some() && !orbits {
        return Err(
            "--up sets the orbit of --target shadertoy and html; the other targets take the camera from the uniform".to_string().into(),
        );
    }
    if section.is_some() && !matches!(target, Target::Html) {
        return Err(
            "--section sets the cut of --target html; the other targets are compiled without sections".to_string().into(),
        );
    }
    let variant = Variant::new(method, section.is_some()).map_err(|e| format!("--section: {e}"))?;
    let report = &mut Report::Terminal;
    let Some((source, scene)) = load(path)? else {
        return Ok(ExitCode::FAILURE);
    };
    if scene.has_blocks() && pick.is_none() {
        let page = page_options(path, None, up, section);
        return compile_scene(
            &source,
            scene,
            (target, variant, page),
            (output, trees, stats),
        );
    }
    let Some(checked) = only(&source, scene, pick, report)? else {
        return Ok(ExitCode::FAILURE);
    };
    let Ok(compiled) =
        tpps::compile_checked(checked, variant).map_err(|d| report_errors(&source, &d, report))
    else {
        return Ok(ExitCode::FAILURE);
    };
    let written: Result<Vec<u8>, ExportError> = match target {
        Target::ShaderToy => compiled
            .shadertoy(&shadertoy_look(&orbit_view(up), &[&compiled.solid])?)
            .map(String::into_bytes),
        Target::Wgsl => Ok(compiled.wgsl()?.into_bytes()),
        Target::Spirv => Ok(words(&compiled.spirv()?)),
        Target::Glsl => Ok(compiled.glsl(stage, false)?.into_bytes()),
        Target::GlslEs => Ok(compiled.glsl(stage, true)?.into_bytes()),
        Target::Html => {
            let options = page_options(path, pick, up, section);
            let data = render::page::SolidData::new(&compiled, &options)?;
            Ok(render::page::page(&data, &options).into_bytes())
        }
        Target::Msl => Ok(compiled.msl()?.into_bytes()),
        Target::Hlsl => Ok(compiled.hlsl()?.into_bytes()),
    };
    let Some(bytes) = refused_or(written, &source, report)? else {
        return Ok(ExitCode::FAILURE);
    };
    if stats {
        stderr_line!(
            "{:<14} {:<22} {:>12} {:>12} {:>14}",
            "function",
            "face, path",
            "tree nodes",
            "graph nodes",
            "IR expressions"
        );
        for ((f, id), kind) in compiled
            .function_stats()
            .iter()
            .zip(FaceId::ALL)
            .zip(compiled.face_kinds())
        {
            let path = match method {
                Method::Exact => kind.name(),
                Method::Paper => "paper newton",
            };
            let face = format!("{}, {path}", compiled.solid.face_name(id));
            stderr_line!(
                "{:<14} {:<22} {:>12} {:>12} {:>14}",
                f.name,
                face,
                f.tree_nodes,
                f.graph_nodes,
                f.ir_expressions
            );
        }
        // After the faces' functions: the fold's and the inside's.
        for f in compiled.function_stats().iter().skip(FaceId::ALL.len()) {
            let what = match &compiled.plan().fold {
                Some(fold) if f.name == "fold_eval" => format!("fold, {} cells", fold.cells.len()),
                _ => "inside, sections".to_string(),
            };
            stderr_line!(
                "{:<14} {:<22} {:>12} {:>12} {:>14}",
                f.name,
                what,
                f.tree_nodes,
                f.graph_nodes,
                f.ir_expressions
            );
        }
    }
    write_trees(trees, compiled.tree())?;
    write_output(output, &bytes, target.is_binary())
}

/// Writes the trees' buffer where `--trees` asks, as the shader's header
/// lays it out (little-endian, `TreeNode` after `TreeNode`; empty where
/// the shader searches no surface).
fn write_trees(path: Option<&Path>, nodes: &[tpps::shader::tree::TreeNode]) -> Result<(), Failure> {
    if let Some(path) = path {
        std::fs::write(path, bytemuck::cast_slice(nodes))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// `tpps compile` of a whole scene: one module of its shapes.
fn compile_scene(
    source: &Source,
    scene: tpps::Scene,
    (target, variant, page): (Target, Variant, render::page::PageOptions),
    (output, trees, stats): (Option<&Path>, Option<&Path>, bool),
) -> Result<ExitCode, Failure> {
    if matches!(target, Target::Glsl | Target::GlslEs) {
        return Err(format!(
            "GLSL holds one entry point a file: pick a solid of the scene with --solid NAME (it holds {}), or compile the whole scene to wgsl, spirv, msl, hlsl, shadertoy or html",
            scene.names().join(", ")
        ).into());
    }
    let compiled = match tpps::compile_scene(&scene, variant) {
        Ok(c) => c,
        Err(d) => {
            report_errors(source, &d, &mut Report::Terminal);
            return Ok(ExitCode::FAILURE);
        }
    };
    let solids: Vec<&tpps::solid::Solid> = scene.solids.iter().map(|s| &s.solid).collect();
    let written: Result<Vec<u8>, ExportError> = match target {
        Target::ShaderToy => compiled
            .shadertoy(&shadertoy_look(&page.view, &solids)?)
            .map(String::into_bytes),
        Target::Spirv => Ok(words(&compiled.spirv()?)),
        Target::Msl => Ok(compiled.msl()?.into_bytes()),
        Target::Hlsl => Ok(compiled.hlsl()?.into_bytes()),
        Target::Html => {
            let data = render::page::SolidData::scene(&compiled, &solids, &page)?;
            Ok(render::page::page(&data, &page).into_bytes())
        }
        _ => Ok(compiled.wgsl()?.into_bytes()),
    };
    let Some(bytes) = refused_or(written, source, &mut Report::Terminal)? else {
        return Ok(ExitCode::FAILURE);
    };
    if stats {
        let module = compiled.naga_module();
        stderr_line!(
            "{} solids, {} shapes: {} functions, {} entry points, {} constants",
            compiled
                .shapes
                .iter()
                .map(|s| s.solids.len())
                .sum::<usize>(),
            compiled.shapes.len(),
            module.functions.len(),
            module.entry_points.len(),
            module.constants.len()
        );
        for (k, shape) in compiled.shapes.iter().enumerate() {
            let names: Vec<&str> = shape.solids.iter().map(|s| s.name.as_str()).collect();
            stderr_line!("shape {k}: {}", names.join(", "));
        }
    }
    write_trees(trees, compiled.tree())?;
    write_output(output, &bytes, target.is_binary())
}

/// The GLSL stage to write: `--stage`, else the one the output's extension
/// names (`.vert`, `.frag`), else the fragment stage; an error where the
/// two disagree (`fs_embed` is a fragment stage: a `.frag` file holds it).
fn glsl_stage(stage: Option<StageArg>, output: Option<&Path>) -> Result<Stage, Failure> {
    let named = output.and_then(|o| Some((o, Stage::from_path(o)?)));
    let fits = |asked: Stage, named: Stage| {
        asked == named || (asked == Stage::Embedded && named == Stage::Fragment)
    };
    match (stage, named) {
        (Some(arg), Some((output, named))) if !fits(arg.into(), named) => Err(format!(
            "`{}` names a {} stage file, but --stage {} writes the {} stage: name the file for its stage, or leave --stage out",
            output.display(),
            if named == Stage::Vertex { "vertex" } else { "fragment" },
            arg.to_possible_value().expect("no variant is skipped").get_name(),
            if Stage::from(arg) == Stage::Vertex { "vertex" } else { "fragment" },
        )
        .into()),
        (Some(arg), _) => Ok(arg.into()),
        (None, named) => Ok(named.map_or(Stage::Fragment, |(_, stage)| stage)),
    }
}

/// SPIR-V words as the bytes of a file, little-endian.
fn words(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

/// What was written; None where the solid refused the form (its
/// diagnostics reported against `source`), an error where a back end
/// failed.
fn refused_or(
    written: Result<Vec<u8>, ExportError>,
    source: &Source,
    report: &mut Report,
) -> Result<Option<Vec<u8>>, Failure> {
    match written {
        Ok(bytes) => Ok(Some(bytes)),
        Err(ExportError::Refused(diagnostics)) => {
            report_errors(source, &diagnostics, report);
            Ok(None)
        }
        Err(e) => Err(e.into()),
    }
}

/// The look `--target shadertoy` bakes: `view` about `solids`, framed for
/// ShaderToy's 16:9 canvas.
fn shadertoy_look(
    view: &View,
    solids: &[&tpps::solid::Solid],
) -> Result<tpps::shader::StandaloneLook, tpps::render::camera::ViewError> {
    view.standalone(&RenderOptions::default(), solids, 16, 9)
}

/// The default view about the vertical `--up` gives (z where none): what
/// the page and ShaderToy orbit from.
pub(crate) fn orbit_view(up: Option<DVec3>) -> View {
    View {
        up: up.unwrap_or(render::camera::DEFAULT_UP),
        ..View::default()
    }
}

/// How a page shows the solid: `tpps render`'s default view and look at
/// its default size, about `up`, cut by `section`; named for the solid
/// picked or the file.
pub(crate) fn page_options(
    path: &Path,
    pick: Option<&str>,
    up: Option<DVec3>,
    section: Option<Plane>,
) -> render::page::PageOptions {
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    render::page::PageOptions {
        name: pick.map_or_else(|| stem.into_owned(), str::to_string),
        view: orbit_view(up),
        render: RenderOptions {
            section,
            ..RenderOptions::default()
        },
        size: render::camera::DEFAULT_SIZE,
    }
}
