//! Diagnostics shared by every stage: a stable code, a message, labelled spans
//! into the source, and help lines, rendered with codespan-reporting.

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;
use std::ops::Range;

/// A byte range into the source text.
pub type Span = Range<usize>;

/// Stable diagnostic codes; `grammar/README.md` lists each with an example.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Code {
    Syntax,
    UnknownName,
    DuplicateDefinition,
    UseBeforeDefinition,
    ReservedName,
    PointOperandType,
    MixedScalarPoint,
    PointFunctionArgument,
    UnknownFunction,
    Arity,
    MissingSolid,
    SolidNotPoint,
    NonConstantRange,
    EmptyRange,
    DuplicateRange,
    NotAParameter,
    DivisionByZero,
    NonFiniteConstant,
    TooDeep,
    TooLarge,
    NameTooLong,
    GraphTooLarge,
    F32Overflow,
    F32Range,
    F32Resolution,
    InvalidUtf8,
    InternalError,
    NotAffine,
}

impl Code {
    pub const ALL: [Code; 28] = [
        Code::Syntax,
        Code::UnknownName,
        Code::DuplicateDefinition,
        Code::UseBeforeDefinition,
        Code::ReservedName,
        Code::PointOperandType,
        Code::MixedScalarPoint,
        Code::PointFunctionArgument,
        Code::UnknownFunction,
        Code::Arity,
        Code::MissingSolid,
        Code::SolidNotPoint,
        Code::NonConstantRange,
        Code::EmptyRange,
        Code::DuplicateRange,
        Code::NotAParameter,
        Code::DivisionByZero,
        Code::NonFiniteConstant,
        Code::TooDeep,
        Code::TooLarge,
        Code::NameTooLong,
        Code::GraphTooLarge,
        Code::F32Overflow,
        Code::F32Range,
        Code::F32Resolution,
        Code::InvalidUtf8,
        Code::InternalError,
        Code::NotAffine,
    ];

    /// The printed code: `E....` for errors, `W....` for warnings.
    pub fn as_str(self) -> &'static str {
        match self {
            Code::Syntax => "E0001",
            Code::UnknownName => "E0002",
            Code::DuplicateDefinition => "E0003",
            Code::UseBeforeDefinition => "E0004",
            Code::ReservedName => "E0005",
            Code::PointOperandType => "E0006",
            Code::MixedScalarPoint => "E0007",
            Code::PointFunctionArgument => "E0008",
            Code::UnknownFunction => "E0009",
            Code::Arity => "E0010",
            Code::MissingSolid => "E0011",
            Code::SolidNotPoint => "E0012",
            Code::NonConstantRange => "E0013",
            Code::EmptyRange => "E0014",
            Code::DuplicateRange => "E0015",
            Code::NotAParameter => "E0016",
            Code::DivisionByZero => "E0017",
            Code::NonFiniteConstant => "E0018",
            Code::TooDeep => "E0019",
            Code::TooLarge => "E0020",
            Code::NameTooLong => "E0021",
            Code::GraphTooLarge => "E0022",
            Code::F32Overflow => "E0023",
            Code::F32Range => "E0024",
            Code::F32Resolution => "E0025",
            Code::InvalidUtf8 => "E0026",
            Code::InternalError => "E0100",
            Code::NotAffine => "W0001",
        }
    }

    pub fn severity(self) -> Severity {
        match self {
            Code::NotAffine => Severity::Warning,
            _ => Severity::Error,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
    pub primary: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub code: Code,
    pub message: String,
    pub labels: Vec<Label>,
    pub help: Vec<String>,
}

impl Diagnostic {
    pub fn new(code: Code, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            message: message.into(),
            labels: Vec::new(),
            help: Vec::new(),
        }
    }

    /// The label on the span the diagnostic is about.
    pub fn with_primary(mut self, span: Span, message: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: true,
        });
        self
    }

    /// A label on a related span (an earlier definition, the other operand).
    pub fn with_secondary(mut self, span: Span, message: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: false,
        });
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help.push(help.into());
        self
    }

    pub fn severity(&self) -> Severity {
        self.code.severity()
    }

    pub fn is_error(&self) -> bool {
        self.severity() == Severity::Error
    }

    fn to_codespan(&self) -> cs::Diagnostic<()> {
        let base = match self.severity() {
            Severity::Error => cs::Diagnostic::error(),
            Severity::Warning => cs::Diagnostic::warning(),
        };
        base.with_code(self.code.as_str())
            .with_message(&self.message)
            .with_labels(
                self.labels
                    .iter()
                    .map(|l| {
                        let label = if l.primary {
                            cs::Label::primary((), l.span.clone())
                        } else {
                            cs::Label::secondary((), l.span.clone())
                        };
                        label.with_message(&l.message)
                    })
                    .collect(),
            )
            .with_notes(self.help.iter().map(|h| format!("help: {h}")).collect())
    }
}

/// Every diagnostic a stage produced, in source order of discovery.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    pub fn push(&mut self, diagnostic: Diagnostic) {
        self.0.push(diagnostic);
    }

    pub fn has_errors(&self) -> bool {
        self.0.iter().any(Diagnostic::is_error)
    }

    pub fn error_count(&self) -> usize {
        self.0.iter().filter(|d| d.is_error()).count()
    }

    pub fn warning_count(&self) -> usize {
        self.0.len() - self.error_count()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter()
    }

    /// Renders every diagnostic against the source, as a terminal would show it.
    /// `color` is for terminals; tests and pipes get plain text.
    pub fn render(&self, file_name: &str, source: &str, color: bool) -> String {
        let file = SimpleFile::new(file_name, source);
        let config = term::Config::default();
        let mut out = String::new();
        for d in &self.0 {
            let diag = d.to_codespan();
            if color {
                let mut buffer = term::termcolor::Buffer::ansi();
                let _ = term::emit_to_write_style(&mut buffer, &config, &file, &diag);
                out.push_str(&String::from_utf8_lossy(buffer.as_slice()));
            } else {
                let mut buffer = String::new();
                let _ = term::emit_to_string(&mut buffer, &config, &file, &diag);
                out.push_str(&buffer);
            }
        }
        out
    }
}
