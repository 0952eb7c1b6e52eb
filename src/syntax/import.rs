//! `import "FILE"`: the parts and names another file defines, read relative
//! to the importing file, spliced in where the import stands. Every file's
//! spans are moved into one span space ([`Sources`]), so a diagnostic in an
//! imported part points into the file it stands in.

use super::ast::{File, Statement};
use crate::diagnostic::{Code, Diagnostic, Diagnostics, SourceFile, Sources};
use crate::syntax::SOLID_NAME;
use std::path::{Path, PathBuf};

/// Files one file may import, through others too.
pub const MAX_IMPORTS: usize = 100;

/// The import state of one check: the files read, those being read.
pub(crate) struct Imports<'s> {
    pub sources: &'s mut Sources,
    pub diagnostics: Diagnostics,
    /// The files being read, the outermost first (a cycle returns to one).
    stack: Vec<PathBuf>,
    /// Every file read once, by its canonical path.
    read: Vec<PathBuf>,
}

impl<'s> Imports<'s> {
    /// The imports of a file at `path` (none known: its imports are then
    /// errors) whose text is the first of `sources`.
    pub fn new(sources: &'s mut Sources, path: Option<&Path>) -> Imports<'s> {
        let root: Vec<PathBuf> = path
            .and_then(|p| p.canonicalize().ok())
            .into_iter()
            .collect();
        Imports {
            sources,
            diagnostics: Diagnostics::default(),
            stack: root.clone(),
            read: root,
        }
    }

    /// Replaces each import of `file` (read from `dir`) by the parts and
    /// names of the file it names (not its `M`, ranges or solids).
    pub fn resolve(&mut self, file: &mut File, dir: Option<&Path>) {
        let statements = std::mem::take(&mut file.statements);
        for statement in statements {
            let Statement::Import { name } = &statement else {
                file.statements.push(statement);
                continue;
            };
            let Some(dir) = dir else {
                self.fail(
                    Code::ImportFailed,
                    &statement,
                    "an import is read relative to its file, and this source has none".to_string(),
                    "check the file by its path (`tpps check FILE`)",
                );
                continue;
            };
            let path = dir.join(&name.name);
            let Ok(canonical) = path.canonicalize() else {
                let why = format!("there is no file `{}` to import", name.name);
                self.fail(
                    Code::ImportFailed,
                    &statement,
                    why,
                    "the path is relative to the importing file's folder",
                );
                continue;
            };
            if let Some(at) = self.stack.iter().position(|p| *p == canonical) {
                let chain: Vec<String> = self.stack[at..]
                    .iter()
                    .chain(std::iter::once(&canonical))
                    .map(|p| {
                        p.file_name()
                            .map_or(String::new(), |n| n.to_string_lossy().into_owned())
                    })
                    .collect();
                let why = format!("the import goes round: {}", chain.join(" → "));
                self.fail(
                    Code::ImportCycle,
                    &statement,
                    why,
                    "a file may import only files that do not import it back",
                );
                continue;
            }
            if self.read.contains(&canonical) {
                // Its definitions are in already.
                continue;
            }
            // `read` holds the importing file too.
            if self.read.len() > MAX_IMPORTS {
                let why = format!("more than {MAX_IMPORTS} files are imported");
                self.fail(Code::TooLarge, &statement, why, "import fewer files");
                continue;
            }
            self.read.push(canonical.clone());
            if let Some(imported) = self.read_file(&statement, &path) {
                self.stack.push(canonical);
                let mut imported = imported;
                self.resolve(&mut imported, path.parent());
                self.stack.pop();
                file.statements
                    .extend(imported.statements.into_iter().filter(definition));
            }
        }
    }

    /// Reads and parses an imported file, its spans moved past the files
    /// before it; None when it could not (said).
    fn read_file(&mut self, import: &Statement, path: &Path) -> Option<File> {
        let bytes = match std::fs::read(path) {
            Ok(bytes) => bytes,
            Err(e) => {
                let why = format!("cannot read `{}`: {e}", import.name().name);
                self.fail(
                    Code::ImportFailed,
                    import,
                    why,
                    "the path is relative to the importing file's folder",
                );
                return None;
            }
        };
        let base = self.sources.next_base();
        self.sources.files.push(SourceFile {
            name: path.display().to_string(),
            text: String::from_utf8_lossy(&bytes).into_owned(),
            base,
        });
        let parsed = super::decode(&bytes).and_then(super::parse);
        match parsed {
            Ok(mut file) => {
                file.statements.iter_mut().for_each(|s| s.shift(base));
                Some(file)
            }
            Err(mut d) => {
                for label in &mut d.labels {
                    label.span = label.span.start + base..label.span.end + base;
                }
                let d = d.with_secondary(import.name().span.clone(), "imported here");
                self.diagnostics.push(d);
                None
            }
        }
    }

    fn fail(&mut self, code: Code, import: &Statement, why: String, help: &str) {
        let span = import.name().span.clone();
        self.diagnostics.push(
            Diagnostic::new(code, why)
                .with_primary(span, "this import")
                .with_help(help),
        );
    }
}

/// What an import takes of a file: its parts and names, not its `M`, ranges
/// or solids.
fn definition(statement: &Statement) -> bool {
    match statement {
        Statement::Part { .. } => true,
        Statement::Binding { name, .. } => name.name != SOLID_NAME,
        _ => false,
    }
}
