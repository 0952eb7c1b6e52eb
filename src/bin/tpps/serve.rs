//! `tpps serve`.

use crate::compile::page_options;
use crate::report::{colour_on_stderr, load_reporting, only, refused, report_errors, Report};
use crate::Failure;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tpps::geom::DVec3;
use tpps::render::{self, section::Plane};
use tpps::{stderr_line, stderr_text};
use tpps::{Method, Variant};

/// The page's data of a file: its whole scene (a file of `solid` blocks,
/// none picked), or its one solid; None where it has errors (reported).
fn page_data(
    path: &Path,
    (variant, pick): (Variant, Option<&str>),
    options: &render::page::PageOptions,
    (report, read): (&mut Report, &mut Vec<PathBuf>),
) -> Result<Option<render::page::SolidData>, String> {
    let Some((source, scene)) = load_reporting(path, report, read)? else {
        return Ok(None);
    };
    let source = &source;
    let data = if scene.has_blocks() && pick.is_none() {
        let Ok(compiled) =
            tpps::compile_scene(&scene, variant).map_err(|d| report_errors(source, &d, report))
        else {
            return Ok(None);
        };
        let solids: Vec<&tpps::solid::Solid> = scene.solids.iter().map(|s| &s.solid).collect();
        render::page::SolidData::scene(&compiled, &solids, options)
    } else {
        let Some(checked) = only(source, scene, pick, report)? else {
            return Ok(None);
        };
        let Ok(compiled) =
            tpps::compile_checked(checked, variant).map_err(|d| report_errors(source, &d, report))
        else {
            return Ok(None);
        };
        render::page::SolidData::new(&compiled, options)
    };
    data.map(Some).map_err(|e| e.to_string())
}

pub(crate) fn serve(
    (path, pick): (PathBuf, Option<String>),
    port: u16,
    (up, section): (Option<DVec3>, Option<Plane>),
) -> Result<ExitCode, Failure> {
    let variant =
        Variant::new(Method::Exact, section.is_some()).map_err(|e| format!("--section: {e}"))?;
    // A file with errors is served (the page shows them until a save
    // fixes it); one that cannot be read is an error, as for `view`.
    tpps::load::read_text(&path).map_err(|e| refused(e, &mut Report::Terminal))?;
    let options = page_options(&path, pick.as_deref(), up, section);
    let server = render::page::serve::Server::bind(port)
        .map_err(|e| format!("cannot listen on 127.0.0.1:{port}: {e}"))?;
    let watched = path.clone();
    // Each save's diagnostics go to the page and to the terminal.
    let build: render::page::serve::Build = Box::new(move |options| {
        let mut report = Report::Text(String::new());
        let mut files = vec![watched.clone()];
        let state = (&mut report, &mut files);
        let compiled = page_data(&watched, (variant, pick.as_deref()), options, state);
        let text = match report {
            Report::Text(text) => text,
            Report::Terminal => String::new(),
        };
        if colour_on_stderr() {
            stderr_text!("{text}");
        } else {
            stderr_text!("{}", render::page::terminal::plain(&text));
        }
        let data = match compiled {
            Ok(Some(compiled)) => {
                stderr_line!("{}: compiled", watched.display());
                Ok(compiled)
            }
            Ok(None) => Err(text),
            Err(e) => {
                stderr_line!("error: {e}");
                Err(format!("{text}error: {e}\n"))
            }
        };
        render::page::serve::Built { data, files }
    });
    stderr_line!(
        "serving {} at http://{}/ (Ctrl-C stops)",
        path.display(),
        server.address()
    );
    server
        .run(&path, options, build)
        .map_err(|e| format!("the server failed: {e}"))?;
    Ok(ExitCode::SUCCESS)
}
