//! Diagnostics shared by every stage: a stable code, a message, labelled spans
//! into the source, and help lines, rendered with codespan-reporting.

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;
use std::ops::Range;

/// A byte range into the source text.
pub type Span = Range<usize>;

/// Stable diagnostic codes; `grammar/README.md` lists each with an example.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Code {
    /// Text that does not parse: an unexpected token or an unclosed bracket.
    Syntax,
    /// A name used but never defined.
    UnknownName,
    /// A name defined twice.
    DuplicateDefinition,
    /// A name used above the statement that defines it.
    UseBeforeDefinition,
    /// A definition of a reserved name: `u`, `v`, `w`, `pi` or a function.
    ReservedName,
    /// A point where only a scalar may stand: in `*`, `/`, `^` or a coordinate.
    PointOperandType,
    /// A scalar and a point added or subtracted, or `~` of a point.
    MixedScalarPoint,
    /// A function applied to a point.
    PointFunctionArgument,
    /// A call of a function that does not exist.
    UnknownFunction,
    /// A function called with the wrong number of arguments.
    Arity,
    /// A file that does not define the solid `M`.
    MissingSolid,
    /// An `M` that is a scalar, not a point.
    SolidNotPoint,
    /// A `param` bound that is not a constant scalar.
    NonConstantRange,
    /// A `param` range that is empty or inverted.
    EmptyRange,
    /// A second `param` range for the same parameter.
    DuplicateRange,
    /// A `param` range for a name other than `u`, `v` or `w`.
    NotAParameter,
    /// A division by a constant zero.
    DivisionByZero,
    /// A constant that is not finite, such as `ln(0)`.
    NonFiniteConstant,
    /// Brackets nested too deep, or too many operators in one statement.
    TooDeep,
    /// A source too long in bytes or in statements.
    TooLarge,
    /// A name longer than 64 characters.
    NameTooLong,
    /// An expression graph past its node limit, while checking or with the derivatives.
    GraphTooLarge,
    /// A constant too large for the shaders' 32-bit floats.
    F32Overflow,
    /// A value of the solid or its derivatives past 32-bit floats, or a coordinate past 1e18.
    F32Range,
    /// A solid too thin, or a range too narrow, for 32-bit floats to resolve where it lies.
    F32Resolution,
    /// A source file that is not valid UTF-8.
    InvalidUtf8,
    /// A solid without volume: M maps the parameter box to a surface, a
    /// curve or a point, or is a number nowhere in it.
    NoVolume,
    /// A line that is neither `NAME = expression` nor `param ...`: a
    /// misspelled keyword, two names in a row.
    MalformedStatement,
    /// A `param` range without `in` or in other brackets than `[lo, hi]`.
    MalformedRange,
    /// A name with a letter outside ASCII.
    NonAsciiName,
    /// A point with other than three coordinates.
    PointArity,
    /// A number followed by a name or a bracket without `*`: `2u`.
    ImplicitProduct,
    /// An operator tpps does not have: `**`, `×`.
    UnknownOperator,
    /// A control character (NUL and the like) in the text.
    ControlCharacter,
    /// A solid's colour that is not a constant point in [0, 1]³.
    BadColor,
    /// `M` at the top level of a file of `solid` blocks.
    SolidOutsideBlock,
    /// A file of several solids where one is expected.
    SceneNotSolid,
    /// A `for` range that is not two constant integers lo <= hi.
    RepeatRange,
    /// A file that imports itself, through others or directly.
    ImportCycle,
    /// An imported file that cannot be read (or an import without a file
    /// to resolve it from).
    ImportFailed,
    /// A bug in the compiler, not a mistake in the source.
    InternalError,
    /// Coefficients of the points in `M` that do not sum to 1.
    NotAffine,
    /// A map that folds: det J changes sign inside the parameter box.
    Folds,
    /// M infinite somewhere in the parameter box (a pole, a logarithm of
    /// zero): the solid reaches infinity.
    Unbounded,
    /// A map that covers part of its image twice without folding (an
    /// angle over two turns, a radius through zero).
    Overlaps,
}

impl Code {
    /// Every code, in order of its number.
    pub const ALL: [Code; 45] = [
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
        Code::NoVolume,
        Code::MalformedStatement,
        Code::MalformedRange,
        Code::NonAsciiName,
        Code::PointArity,
        Code::ImplicitProduct,
        Code::UnknownOperator,
        Code::ControlCharacter,
        Code::BadColor,
        Code::SolidOutsideBlock,
        Code::SceneNotSolid,
        Code::RepeatRange,
        Code::ImportCycle,
        Code::ImportFailed,
        Code::InternalError,
        Code::NotAffine,
        Code::Folds,
        Code::Unbounded,
        Code::Overlaps,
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
            Code::NoVolume => "E0027",
            Code::MalformedStatement => "E0028",
            Code::MalformedRange => "E0029",
            Code::NonAsciiName => "E0030",
            Code::PointArity => "E0031",
            Code::ImplicitProduct => "E0032",
            Code::UnknownOperator => "E0033",
            Code::ControlCharacter => "E0034",
            Code::BadColor => "E0035",
            Code::SolidOutsideBlock => "E0036",
            Code::SceneNotSolid => "E0037",
            Code::RepeatRange => "E0038",
            Code::ImportCycle => "E0039",
            Code::ImportFailed => "E0040",
            Code::InternalError => "E0100",
            Code::NotAffine => "W0001",
            Code::Folds => "W0002",
            Code::Unbounded => "W0003",
            Code::Overlaps => "W0004",
        }
    }

    /// Whether the code reports an error or a warning: `NotAffine`,
    /// `Folds`, `Unbounded` and `Overlaps` warn.
    pub fn severity(self) -> Severity {
        match self {
            Code::NotAffine | Code::Folds | Code::Unbounded | Code::Overlaps => Severity::Warning,
            _ => Severity::Error,
        }
    }
}

/// How serious a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// A mistake that stops the solid from being compiled.
    Error,
    /// A likely mistake that is reported while the solid is still compiled.
    Warning,
}

/// A message attached to a span of the source.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// The bytes of the source the label points at.
    pub span: Span,
    /// The text shown at the span.
    pub message: String,
    /// Whether this is the span the diagnostic is about, not a related one.
    pub primary: bool,
}

/// One reported mistake: its code, a message, labelled spans and help lines.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// Which mistake this is; it also decides the severity.
    pub code: Code,
    /// The headline, shown next to the code.
    pub message: String,
    /// The spans to show in the source, each with its message.
    pub labels: Vec<Label>,
    /// Hints on fixing the mistake, shown as `help:` notes after the source.
    pub help: Vec<String>,
}

impl Diagnostic {
    /// A diagnostic with no labels or help yet.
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

    /// A help line, hinting at a fix.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help.push(help.into());
        self
    }

    /// The severity of its code.
    pub fn severity(&self) -> Severity {
        self.code.severity()
    }

    /// Whether it is an error, not a warning.
    pub fn is_error(&self) -> bool {
        self.severity() == Severity::Error
    }

    fn to_codespan(&self, sources: &Sources) -> cs::Diagnostic<usize> {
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
                        let (file, span) = sources.locate(&l.span);
                        let label = if l.primary {
                            cs::Label::primary(file, span)
                        } else {
                            cs::Label::secondary(file, span)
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

/// Each diagnostic's code and headline, a line each, without the source
/// (`Diagnostics::render_sources` shows them against it).
impl std::fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let lines: Vec<String> = self
            .0
            .iter()
            .map(|d| {
                let severity = if d.is_error() { "error" } else { "warning" };
                format!("{severity}[{}]: {}", d.code.as_str(), d.message)
            })
            .collect();
        write!(f, "{}", lines.join("\n"))
    }
}

impl std::error::Error for Diagnostics {}

impl Diagnostics {
    /// Adds a diagnostic after the others.
    pub fn push(&mut self, diagnostic: Diagnostic) {
        self.0.push(diagnostic);
    }

    /// Whether any diagnostic is an error, which means the stage failed.
    pub fn has_errors(&self) -> bool {
        self.0.iter().any(Diagnostic::is_error)
    }

    /// Number of errors.
    pub fn error_count(&self) -> usize {
        self.0.iter().filter(|d| d.is_error()).count()
    }

    /// Number of warnings.
    pub fn warning_count(&self) -> usize {
        self.0.len() - self.error_count()
    }

    /// Whether there are no diagnostics, errors or warnings.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The diagnostics in the order they were pushed.
    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter()
    }

    /// Renders every diagnostic against the source, as a terminal would show it.
    /// `color` is for terminals; tests and pipes get plain text.
    pub fn render(&self, file_name: &str, source: &str, color: bool) -> String {
        self.render_sources(&Sources::one(file_name, source), color)
    }

    /// [`Diagnostics::render`] against the files of `sources` (a file and
    /// those it imports), each span shown in the file it falls in.
    pub fn render_sources(&self, sources: &Sources, color: bool) -> String {
        let mut files = SimpleFiles::new();
        for f in &sources.files {
            // A one-byte control character draws as nothing (and may move
            // the terminal's cursor): show a space in its place, so a
            // caret under it has a column.
            let shown: String = f
                .text
                .chars()
                .map(|c| {
                    let invisible = c.is_control() && !matches!(c, '\n' | '\r' | '\t');
                    if invisible && c.len_utf8() == 1 {
                        ' '
                    } else {
                        c
                    }
                })
                .collect();
            files.add(f.name.clone(), shown);
        }
        let config = term::Config::default();
        let mut out = String::new();
        for d in &self.0 {
            let diag = d.to_codespan(sources);
            if color {
                let mut buffer = term::termcolor::Buffer::ansi();
                let _ = term::emit_to_write_style(&mut buffer, &config, &files, &diag);
                out.push_str(&String::from_utf8_lossy(buffer.as_slice()));
            } else {
                let mut buffer = String::new();
                let _ = term::emit_to_string(&mut buffer, &config, &files, &diag);
                out.push_str(&buffer);
            }
        }
        out
    }
}

/// The source files spans point into: a file and the files it imports,
/// one span space for all (each file's spans start at its `base`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sources {
    /// The files, the importing one first.
    pub files: Vec<SourceFile>,
}

/// One file of [`Sources`].
#[derive(Clone, Debug, PartialEq)]
pub struct SourceFile {
    /// The name shown with its diagnostics (its path).
    pub name: String,
    /// Its text.
    pub text: String,
    /// Where its spans start.
    pub base: usize,
}

impl Sources {
    /// A single file, its spans from 0.
    pub fn one(name: &str, text: &str) -> Sources {
        Sources {
            files: vec![SourceFile {
                name: name.to_string(),
                text: text.to_string(),
                base: 0,
            }],
        }
    }

    /// Where the next file's spans start: past every file so far.
    pub fn next_base(&self) -> usize {
        self.files.last().map_or(0, |f| f.base + f.text.len() + 1)
    }

    /// The file a span falls in and the span within it.
    fn locate(&self, span: &Span) -> (usize, Span) {
        let k = self
            .files
            .iter()
            .rposition(|f| f.base <= span.start)
            .unwrap_or(0);
        let base = self.files.get(k).map_or(0, |f| f.base);
        (k, span.start - base..span.end - base)
    }
}

/// The closest candidate within a small edit distance, if any (letter
/// case aside).
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| (distance(&name.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|&(d, c)| (d, c))
        .map(|(_, c)| c)
}

/// Edits from `a` to `b`: insertions, deletions, substitutions and swaps
/// of two neighbouring letters (the optimal string alignment distance), so
/// that `lge` is one edit from `leg`.
fn distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    // d[i][j]: edits from a's first i letters to b's first j.
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let substitution = d[i - 1][j - 1] + usize::from(a[i - 1] != b[j - 1]);
            let mut best = substitution.min(d[i - 1][j] + 1).min(d[i][j - 1] + 1);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = best;
        }
    }
    d[a.len()][b.len()]
}
