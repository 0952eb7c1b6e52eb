//! The reserved names, the function table, and "did you mean" suggestions.

use crate::expr::{BinaryFn, UnaryFn};

/// Names a file may use but never define (the functions come on top).
pub const RESERVED: [&str; 4] = ["u", "v", "w", "pi"];

#[derive(Clone, Copy, Debug)]
pub enum Function {
    Unary(UnaryFn),
    Binary(BinaryFn),
}

impl Function {
    pub fn arity(self) -> usize {
        match self {
            Function::Unary(_) => 1,
            Function::Binary(_) => 2,
        }
    }
}

pub const FUNCTIONS: [(&str, Function); 12] = [
    ("sqrt", Function::Unary(UnaryFn::Sqrt)),
    ("exp", Function::Unary(UnaryFn::Exp)),
    ("ln", Function::Unary(UnaryFn::Ln)),
    ("sin", Function::Unary(UnaryFn::Sin)),
    ("cos", Function::Unary(UnaryFn::Cos)),
    ("tan", Function::Unary(UnaryFn::Tan)),
    ("asin", Function::Unary(UnaryFn::Asin)),
    ("acos", Function::Unary(UnaryFn::Acos)),
    ("atan", Function::Unary(UnaryFn::Atan)),
    ("abs", Function::Unary(UnaryFn::Abs)),
    ("atan2", Function::Binary(BinaryFn::Atan2)),
    ("pow", Function::Binary(BinaryFn::Pow)),
];

pub fn function(name: &str) -> Option<Function> {
    FUNCTIONS.iter().find(|f| f.0 == name).map(|f| f.1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::did_you_mean;

    #[test]
    fn suggestions() {
        assert_eq!(did_you_mean("b", ["A", "B", "C"]), Some("B"));
        assert_eq!(
            did_you_mean("sinn", FUNCTIONS.iter().map(|f| f.0)),
            Some("sin")
        );
        assert_eq!(did_you_mean("xyz", ["A", "B"]), None);
        // Two neighbouring letters swapped are one edit.
        assert_eq!(did_you_mean("lge", ["leg", "top"]), Some("leg"));
        assert_eq!(did_you_mean("Leg", ["leg", "top"]), Some("leg"));
    }
}
