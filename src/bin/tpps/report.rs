//! Reading a source file, checking it, and reporting its diagnostics (to
//! the terminal, or as a text for `serve`'s page).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use tpps::diagnostic::{Diagnostics, Sources};
use tpps::{stderr_line, stderr_text};
use tpps::{LoadError, Variant};

/// A source file that was read and checked, for diagnostics to point into.
pub(crate) struct Source {
    /// Its name, as given.
    pub(crate) name: String,
    /// The file and its imports.
    sources: Sources,
}

/// Where a command's diagnostics go: the terminal, or a text for a page to
/// show (`tpps serve`), as a terminal shows it, colours and all.
pub(crate) enum Report {
    Terminal,
    Text(String),
}

impl Report {
    /// Diagnostics against the files they point into.
    fn diagnostics(&mut self, sources: &Sources, diagnostics: &Diagnostics) {
        if diagnostics.is_empty() {
            return;
        }
        match self {
            Report::Terminal => {
                stderr_text!(
                    "{}",
                    diagnostics.render_sources(sources, colour_on_stderr())
                );
            }
            Report::Text(text) => *text += &diagnostics.render_sources(sources, true),
        }
    }

    /// A line of its own.
    fn line(&mut self, line: &str) {
        match self {
            Report::Terminal => stderr_line!("{line}"),
            Report::Text(text) => *text += &format!("{line}\n"),
        }
    }
}

/// Whether stderr takes colours: a terminal, and no NO_COLOR
/// (https://no-color.org: set and not empty turns colour off).
pub(crate) fn colour_on_stderr() -> bool {
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    std::io::stderr().is_terminal() && !no_color
}

/// Reports a file's diagnostics and says how many errors stopped it.
pub(crate) fn report_errors(source: &Source, diagnostics: &Diagnostics, report: &mut Report) {
    report.diagnostics(&source.sources, diagnostics);
    let n = diagnostics.error_count();
    report.line(&format!(
        "{}: {n} error{}, not compiled",
        source.name,
        if n == 1 { "" } else { "s" }
    ));
}

/// Reads and checks a file of one solid or a scene, reporting its
/// diagnostics to the terminal: [`load_reporting`].
pub(crate) fn load(path: &Path) -> Result<Option<(Source, tpps::Scene)>, String> {
    load_reporting(path, &mut Report::Terminal, &mut Vec::new())
}

/// Reads and checks a file, reporting its diagnostics to `report` and
/// putting the files its imports read in `read`: the scene where it has
/// no errors (None where it has), an error where it cannot be read as
/// text.
pub(crate) fn load_reporting(
    path: &Path,
    report: &mut Report,
    read: &mut Vec<PathBuf>,
) -> Result<Option<(Source, tpps::Scene)>, String> {
    let loaded = tpps::load(path).map_err(|e| refused(e, report))?;
    read.extend(loaded.imports());
    let source = Source {
        name: loaded.name,
        sources: loaded.sources,
    };
    match loaded.checked {
        Ok(scene) => {
            report.diagnostics(&source.sources, &scene.warnings);
            Ok(Some((source, scene)))
        }
        Err(diagnostics) => {
            report_errors(&source, &diagnostics, report);
            Ok(None)
        }
    }
}

/// What a file that cannot be read as text says: its diagnostic, where
/// it is one (not UTF-8), reported, and the error.
pub(crate) fn refused(e: LoadError, report: &mut Report) -> String {
    if let LoadError::NotText {
        sources,
        diagnostics,
        ..
    } = &e
    {
        report.diagnostics(sources, diagnostics);
    }
    e.to_string()
}

/// A file's solids as a command that needs them finite works on them:
/// read, checked and picked ([`picked`]), with whether the file is a
/// scene. One that reaches infinity (W0003) is refused: no integral, mesh
/// or list of crossings holds it, and its numbers would look like a
/// solid's. None where the file has errors (reported).
pub(crate) fn load_bounded(
    path: &Path,
    pick: Option<&str>,
    what: &str,
) -> Result<Option<(Source, bool, Vec<tpps::NamedSolid>)>, String> {
    let Some((source, scene)) = load(path)? else {
        return Ok(None);
    };
    if scene.is_unbounded() {
        return Err(format!(
            "cannot {what} `{}`: the solid is unbounded (W0003 above)",
            source.name
        ));
    }
    let blocks = scene.has_blocks();
    let solids = picked(&source, scene, pick)?;
    Ok(Some((source, blocks, solids)))
}

/// The solid of a checked `scene` a command works on: the one named
/// `pick` (an error where the file has none of that name), or the file's
/// only one (a scene of several is E0037); printing the diagnostics. None
/// when they hold errors.
pub(crate) fn only(
    source: &Source,
    scene: tpps::Scene,
    pick: Option<&str>,
    report: &mut Report,
) -> Result<Option<tpps::Checked>, String> {
    if pick.is_none() {
        return Ok(scene
            .into_only()
            .map_err(|d| report_errors(source, &d, report))
            .ok());
    }
    let warnings = scene.warnings.clone();
    let named = picked(source, scene, pick)?.remove(0);
    Ok(Some(tpps::Checked {
        solid: named.solid,
        warnings,
    }))
}

/// Compiles each of `solids` (of `source`), with its colour; None (the
/// errors reported) where one fails.
pub(crate) fn compile_solids(
    source: &Source,
    solids: Vec<tpps::NamedSolid>,
    variant: Variant,
    report: &mut Report,
) -> Option<Vec<(tpps::Compiled, Option<[f64; 3]>)>> {
    let mut compiled = Vec::with_capacity(solids.len());
    for named in solids {
        let checked = tpps::Checked {
            solid: named.solid,
            warnings: Diagnostics::default(),
        };
        match tpps::compile_checked(checked, variant) {
            Ok(c) => compiled.push((c, named.color)),
            Err(diagnostics) => {
                report_errors(source, &diagnostics, report);
                return None;
            }
        }
    }
    Some(compiled)
}

/// The solids a command on the whole scene works on: the one named
/// `pick`, or all.
pub(crate) fn picked(
    source: &Source,
    scene: tpps::Scene,
    pick: Option<&str>,
) -> Result<Vec<tpps::NamedSolid>, String> {
    scene.pick(pick).map_err(|e| match e {
        tpps::PickError::NotAScene => format!("`{}` {e}; leave --solid out", source.name),
        tpps::PickError::NoSuchSolid { .. } => format!("`{}` {e}", source.name),
    })
}
