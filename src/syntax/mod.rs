//! Source text → syntax tree. The grammar is `grammar/tpps.pest`.

pub(crate) mod ast;
mod hints;
pub(crate) mod import;
mod parser;

pub(crate) use parser::parse;
pub use parser::{MAX_NAME, MAX_NESTING, MAX_OPERATORS, MAX_SOURCE_BYTES, MAX_STATEMENTS};

use crate::diagnostic::{Code, Diagnostic};

/// The name of the solid in every file.
pub const SOLID_NAME: &str = "M";

/// The text of a source file's bytes: UTF-8, or an error at the first byte
/// that is not (the span is the same in the text that
/// `String::from_utf8_lossy` shows, which agrees up to there).
pub fn decode(bytes: &[u8]) -> Result<&str, Diagnostic> {
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let bad = e.error_len().unwrap_or(bytes.len() - at);
        let shown: Vec<String> = bytes[at..at + bad]
            .iter()
            .map(|b| format!("0x{b:02x}"))
            .collect();
        Diagnostic::new(Code::InvalidUtf8, "the file is not valid UTF-8 text")
            .with_primary(
                at..at + 1,
                format!("byte {} here ({})", at, shown.join(" ")),
            )
            .with_help(
                "save the file as UTF-8 (names and numbers are ASCII; comments may be any Unicode)",
            )
    })
}
