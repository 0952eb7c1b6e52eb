//! `tpps view`.

use crate::args::LookArgs;
use crate::report::{compile_solids, load_reporting, picked, refused, Report};
use crate::Failure;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tpps::render;
use tpps::stderr_line;
use tpps::{Method, Variant};

/// Compiles what `view` shows of the file at `path`: the solid `pick`
/// names, or every solid (a scene's, or a plain file's one); None where it
/// has errors (reported), an error where it cannot be read.
fn compile_file(
    path: &Path,
    (variant, pick): (Variant, Option<&str>),
    report: &mut Report,
    read: &mut Vec<PathBuf>,
) -> Result<Option<render::window::Loadable>, String> {
    let Some((source, scene)) = load_reporting(path, report, read)? else {
        return Ok(None);
    };
    let blocks = scene.has_blocks();
    let solids = picked(&source, scene, pick)?;
    Ok(
        compile_solids(&source, solids, variant, report).map(|solids| render::window::Loadable {
            solids,
            scene: blocks,
        }),
    )
}

pub(crate) fn view(
    (path, pick): (PathBuf, Option<String>),
    (width, height): (u32, u32),
    look: &LookArgs,
    (screenshot, frames): (Option<PathBuf>, Option<u32>),
    pipeline: Option<render::Pipeline>,
) -> Result<ExitCode, Failure> {
    look.view().validate()?;
    let method = look.variant()?.method;
    let section = look.section.is_some();
    let reload_path = path.clone();
    let (mut loaded, mut tried) = (false, false);
    let mut reload = move |method: Method| -> render::window::Reloaded {
        let variant = Variant { method, section };
        let mut files = Vec::new();
        let report = &mut Report::Terminal;
        let compiled =
            match compile_file(&reload_path, (variant, pick.as_deref()), report, &mut files) {
                Ok(compiled) => compiled,
                Err(e) => {
                    stderr_line!("error: {e}");
                    None
                }
            };
        let message = match (&compiled, loaded) {
            (None, true) => "not reloaded; keeping the last good solid",
            (None, false) => "not compiled yet; the window waits for a save that compiles",
            (Some(_), true) => "reloaded",
            (Some(_), false) if tried => "compiled",
            (Some(_), false) => "",
        };
        loaded |= compiled.is_some();
        tried = true;
        if !message.is_empty() {
            stderr_line!("{}: {message}", reload_path.display());
        }
        render::window::Reloaded {
            file: compiled,
            read: files,
        }
    };
    // A file with errors opens too: the window waits for a save that
    // compiles. One that cannot be read is an error.
    tpps::load::read_text(&path).map_err(|e| refused(e, &mut Report::Terminal))?;
    let first = reload(method);
    let options = render::window::ViewerOptions {
        path,
        view: look.view(),
        render: look.options(),
        method,
        pipeline,
        width,
        height,
        screenshot,
        frames,
    };
    render::window::run(options, first, Box::new(reload))?;
    Ok(ExitCode::SUCCESS)
}
