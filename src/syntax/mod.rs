//! Source text → syntax tree. The grammar is `grammar/tpps.pest`.

pub mod ast;
mod parser;

pub use parser::{parse, MAX_NAME, MAX_NESTING, MAX_OPERATORS, MAX_SOURCE_BYTES, MAX_STATEMENTS};
