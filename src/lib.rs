//! tpps compiles solids written as point-calculus equations into GPU
//! ray-casting shaders, and renders them.
//!
//! The stages, each a module: [`syntax`] (source → syntax tree), [`check`]
//! (syntax tree → [`solid::Solid`] in the [`expr`] graph), [`intersect`]
//! (exact ray–solid intersection on the CPU).

pub mod check;
pub mod diagnostic;
pub mod expr;
pub mod intersect;
pub mod solid;
pub mod syntax;

use diagnostic::Diagnostics;

/// A solid that passed every check, with the warnings it produced.
#[derive(Clone, Debug)]
pub struct Checked {
    pub solid: solid::Solid,
    pub warnings: Diagnostics,
}

/// Parses and checks a solid file. Errors (and any warnings found with them)
/// come back as diagnostics; a file with errors never yields a solid.
pub fn check_source(source: &str) -> Result<Checked, Diagnostics> {
    let file = syntax::parse(source).map_err(|d| Diagnostics(vec![d]))?;
    match check::check(&file) {
        (Some(solid), warnings) => Ok(Checked { solid, warnings }),
        (None, diagnostics) => Err(diagnostics),
    }
}
