//! A model's file read from disk and checked: its text, the files it
//! imports, and the solids picked from it by name. What every command
//! starts from.

use crate::diagnostic::{did_you_mean, Code, Diagnostics, Sources};
use crate::{check_scene_at, NamedSolid, Scene};
use std::path::{Path, PathBuf};

/// A file that was read: the sources its diagnostics point into (the file
/// first, then what it imports) and the check's verdict.
#[derive(Debug)]
pub struct Loaded {
    /// The file's name as given (its path), for messages.
    pub name: String,
    /// The file and its imports.
    pub sources: Sources,
    /// Its solids, or the errors that stopped them.
    pub checked: Result<Scene, Diagnostics>,
}

/// A file that could not be read as text.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file system refused it (missing, a folder, no permission).
    #[error("cannot read `{}`: {source}", path.display())]
    Read {
        /// The path given.
        path: PathBuf,
        /// What the file system said.
        #[source]
        source: std::io::Error,
    },
    /// Its bytes are not UTF-8: a diagnostic (E0036) against the text as
    /// far as it can be read.
    #[error("{name}: 1 error, not compiled")]
    NotText {
        /// The file's name.
        name: String,
        /// The text as `String::from_utf8_lossy` shows it.
        sources: Sources,
        /// The diagnostic at the first byte that is not UTF-8.
        diagnostics: Diagnostics,
    },
}

/// Reads and checks the file at `path`, with its imports (read relative
/// to it).
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    let text = read_text(path)?;
    let (checked, sources) = check_scene_at(&text, path);
    Ok(Loaded {
        name: path.display().to_string(),
        sources,
        checked,
    })
}

/// Reads the file at `path` as text, unchecked.
pub fn read_text(path: &Path) -> Result<String, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let name = path.display().to_string();
    match crate::syntax::decode(&bytes) {
        Ok(text) => Ok(text.to_string()),
        Err(diagnostic) => Err(LoadError::NotText {
            sources: Sources::one(&name, &String::from_utf8_lossy(&bytes)),
            name,
            diagnostics: Diagnostics(vec![diagnostic]),
        }),
    }
}

impl Loaded {
    /// The files its imports read (the file itself left out).
    pub fn imports(&self) -> impl Iterator<Item = PathBuf> + '_ {
        self.sources
            .files
            .iter()
            .skip(1)
            .map(|f| PathBuf::from(&f.name))
    }
}

/// A solid asked for by a name the file does not give it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PickError {
    /// The file is one solid (`M = …`): it has no names to pick by.
    #[error("is one solid (`M = …`, no `solid` blocks): only a scene's solids are picked by name")]
    NotAScene,
    /// No solid of the scene has the name.
    #[error("holds no solid `{name}`{}; it holds {}", suggestion.as_ref().map_or(String::new(), |s| format!(" (did you mean `{s}`?)")), names.join(", "))]
    NoSuchSolid {
        /// The name asked for.
        name: String,
        /// The scene's name nearest to it, where one is near.
        suggestion: Option<String>,
        /// The scene's names, in order.
        names: Vec<String>,
    },
}

impl Scene {
    /// The solids a command works on: the one named `name`, or every one.
    pub fn pick(self, name: Option<&str>) -> Result<Vec<NamedSolid>, PickError> {
        let Some(name) = name else {
            return Ok(self.solids);
        };
        if !self.has_blocks() {
            return Err(PickError::NotAScene);
        }
        let names: Vec<String> = self.names().into_iter().map(String::from).collect();
        let one: Vec<NamedSolid> = self.solids.into_iter().filter(|s| s.name == name).collect();
        if one.is_empty() {
            let suggestion = did_you_mean(name, names.iter().map(String::as_str)).map(String::from);
            return Err(PickError::NoSuchSolid {
                name: name.to_string(),
                suggestion,
                names,
            });
        }
        Ok(one)
    }

    /// Whether the check found a solid that reaches infinity (W0003): no
    /// integral or mesh holds it, and its numbers would look like a
    /// solid's.
    pub fn is_unbounded(&self) -> bool {
        self.warnings.0.iter().any(|d| d.code == Code::Unbounded)
    }
}
