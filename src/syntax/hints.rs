//! What a syntax error most likely is, found from the text around where
//! the parser stopped: a misspelled keyword, a range in the wrong
//! brackets, a name that is not ASCII, a point without three coordinates, a
//! product without `*`, an operator tpps does not have, a control
//! character. Each class has its code; anything else stays E0001.

use crate::diagnostic::{did_you_mean, Code, Diagnostic};

/// The keyword a statement may start with.
const PARAM: &str = "param";
/// The words that start a statement other than `NAME = ...`.
const KEYWORDS: [&str; 5] = [PARAM, "solid", "part", "for", "import"];

/// The likely mistake at byte `at` of `source`, where parsing stopped.
pub fn hint(source: &str, at: usize) -> Option<Diagnostic> {
    let found = source[at..].chars().next();
    if let Some(c) = found {
        if c.is_control() && !matches!(c, '\n' | '\r' | '\t') {
            return Some(control_character(c, at));
        }
        if !c.is_ascii() {
            return Some(non_ascii(source, c, at));
        }
    }
    statement(source, at)
        .or_else(|| double_star(source, at))
        .or_else(|| implicit_product(source, at))
        .or_else(|| point_arity(source, at))
}

/// Where the statement around `at` starts: after the last line break or
/// `;` before it (a continued line is part of it).
fn statement_start(source: &str, at: usize) -> usize {
    // After a byte order mark, which the grammar skips.
    let mut start = if source.starts_with('\u{FEFF}') { 3 } else { 0 };
    for (i, c) in source[..at].char_indices() {
        let continued = c == '\n' && source[..i].trim_end_matches('\r').ends_with('\\');
        if (c == '\n' && !continued) || c == ';' {
            start = i + 1;
        }
    }
    start
}

fn control_character(c: char, at: usize) -> Diagnostic {
    let name = if c == '\0' {
        " (NUL)".to_string()
    } else {
        String::new()
    };
    let code = format!("U+{:04X}{name}", c as u32);
    Diagnostic::new(
        Code::ControlCharacter,
        format!("the text holds the control character {code}"),
    )
    .with_primary(at..at + c.len_utf8(), format!("{code} here"))
    .with_help("a tpps file is plain UTF-8 text: was it saved as UTF-16, or is it not a text file?")
}

/// Unicode operators people type, and what tpps writes for them.
const OPERATOR_LOOKALIKES: [(char, &str); 6] = [
    ('×', "*"),
    ('·', "*"),
    ('−', "-"),
    ('÷', "/"),
    ('²', "^2"),
    ('³', "^3"),
];

/// Greek letters people name things by, spelled in ASCII.
const GREEK: [(char, &str); 13] = [
    ('π', "pi"),
    ('α', "alpha"),
    ('β', "beta"),
    ('γ', "gamma"),
    ('δ', "delta"),
    ('θ', "theta"),
    ('λ', "lambda"),
    ('μ', "mu"),
    ('ρ', "rho"),
    ('σ', "sigma"),
    ('τ', "tau"),
    ('φ', "phi"),
    ('ω', "omega"),
];

fn non_ascii(source: &str, c: char, at: usize) -> Diagnostic {
    let span = at..at + c.len_utf8();
    if let Some((_, ascii)) = OPERATOR_LOOKALIKES.iter().find(|(u, _)| *u == c) {
        return Diagnostic::new(
            Code::UnknownOperator,
            format!("`{c}` is not an operator of tpps"),
        )
        .with_primary(span, format!("write `{ascii}`"))
        .with_help("the operators are + - * / ^ and ~ (1 - x)");
    }
    // The whole word the letter is in.
    let end = source[at..]
        .char_indices()
        .find(|(_, c)| !(c.is_alphanumeric() || *c == '_'))
        .map_or(source.len(), |(i, _)| at + i);
    let start = source[..at]
        .char_indices()
        .rev()
        .take_while(|(_, c)| c.is_alphanumeric() || *c == '_')
        .last()
        .map_or(at, |(i, _)| i);
    let word = &source[start..end.max(at + c.len_utf8())];
    let spelled: String = word
        .chars()
        .map(|c| {
            GREEK
                .iter()
                .find(|(g, _)| *g == c)
                .map_or_else(|| c.to_string(), |(_, s)| s.to_string())
        })
        .collect();
    let help = if spelled.is_ascii() && spelled != word {
        format!("names are ASCII letters, digits and `_`: write `{spelled}`")
    } else {
        "names are ASCII letters, digits and `_` (comments may hold any text)".to_string()
    };
    let message = if word.chars().count() == 1 {
        format!("`{word}` is not an ASCII letter, so not a name")
    } else {
        format!("`{word}` is not a name: `{c}` is not an ASCII letter")
    };
    Diagnostic::new(Code::NonAsciiName, message)
        .with_primary(start..start + word.len(), "not ASCII")
        .with_help(help)
}

/// The ASCII word (name) starting at `at`, if any.
fn word_at(source: &str, at: usize) -> Option<&str> {
    let rest = &source[at..];
    let len = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    (len > 0 && !rest.starts_with(|c: char| c.is_ascii_digit())).then(|| &rest[..len])
}

/// Skips spaces and tabs from `at`.
fn skip_blanks(source: &str, at: usize) -> usize {
    at + source[at..].len() - source[at..].trim_start_matches([' ', '\t']).len()
}

/// A statement that is neither `NAME = expression` nor a well-formed
/// `param NAME in [lo, hi]`, when the parser stopped in its first words.
fn statement(source: &str, at: usize) -> Option<Diagnostic> {
    let start = skip_blanks(source, statement_start(source, at));
    let first = word_at(source, start)?;
    let after_first = skip_blanks(source, start + first.len());
    if first == PARAM {
        let name = word_at(source, after_first)?;
        let after_name = skip_blanks(source, after_first + name.len());
        let rest = &source[after_name..];
        if rest.starts_with('=') {
            return Some(
                Diagnostic::new(Code::MalformedRange, "a parameter's range follows `in`")
                    .with_primary(after_name..after_name + 1, "expected `in`")
                    .with_help(format!("write `param {name} in [lo, hi]`")),
            );
        }
        if let Some(bracket) = rest.strip_prefix("in").map(|r| skip_blanks(r, 0)) {
            let open = after_name + 2 + bracket;
            if source[open..].starts_with(['(', '{']) {
                return Some(
                    Diagnostic::new(Code::MalformedRange, "ranges are written `[lo, hi]`")
                        .with_primary(open..open + 1, "expected `[`")
                        .with_help(format!(
                            "write `param {name} in [lo, hi]`, with square brackets (the range includes both ends)"
                        )),
                );
            }
        }
        return None;
    }
    // Two words in a row where a statement starts: not `NAME =`.
    let second = word_at(source, after_first)?;
    if at > after_first + second.len() {
        return None;
    }
    // A statement of a keyword went wrong further on: the parser's own
    // message says where.
    if KEYWORDS[1..].contains(&first) {
        return None;
    }
    let span = start..start + first.len();
    let mut diagnostic = Diagnostic::new(
        Code::MalformedStatement,
        format!("`{first} {second}` does not start a statement"),
    );
    if let Some(keyword) = did_you_mean(first, KEYWORDS) {
        diagnostic = diagnostic
            .with_primary(span, "unknown word")
            .with_help(format!("did you mean `{keyword}`?"));
    } else {
        diagnostic = diagnostic
            .with_primary(span, "expected `=` after this name")
            .with_help("a statement is `NAME = expression`, `param NAME in [lo, hi]`, `solid`, `part`, `for` or `import` (grammar/README.md)");
    }
    Some(diagnostic)
}

/// `**` for a power.
fn double_star(source: &str, at: usize) -> Option<Diagnostic> {
    let before = source[..at].trim_end_matches([' ', '\t']);
    (source[at..].starts_with('*') && before.ends_with('*')).then(|| {
        let star = before.len() - 1;
        Diagnostic::new(Code::UnknownOperator, "`**` is not an operator of tpps")
            .with_primary(star..at + 1, "write `^` for a power")
            .with_help("powers are `^`: `u^2`")
    })
}

/// A number directly followed by a name or a bracket: `2u`, `3(u + v)`.
fn implicit_product(source: &str, at: usize) -> Option<Diagnostic> {
    let rest = &source[at..];
    let next = word_at(source, at).map_or_else(|| rest.starts_with('(').then_some("("), Some)?;
    let before = &source[..at];
    let digits = before.len()
        - before
            .trim_end_matches(|c: char| c.is_ascii_digit() || c == '.')
            .len();
    if digits == 0 {
        return None;
    }
    let number = &before[at - digits..];
    let shown = if next == "(" { "(…)" } else { next };
    Some(
        Diagnostic::new(
            Code::ImplicitProduct,
            format!("`{number}{next}`: a number and what follows it need `*` between them"),
        )
        .with_primary(
            at - digits..at + next.len(),
            format!("write `{number}*{shown}`"),
        )
        .with_help("tpps has no implicit multiplication"),
    )
}

/// The innermost bracket opened in `source[start..at]` and not closed
/// there (a comment ends the scan).
pub fn innermost_open(source: &str, start: usize, at: usize) -> Option<usize> {
    let mut open = Vec::new();
    for (i, c) in source[start..at].char_indices() {
        match c {
            '(' | '[' => open.push(start + i),
            ')' | ']' => {
                open.pop();
            }
            '#' => break,
            _ => {}
        }
    }
    open.last().copied()
}

/// A bracket of coordinates with other than three: `(u, v)`, `(u, v, w, 1)`.
fn point_arity(source: &str, at: usize) -> Option<Diagnostic> {
    let opened = innermost_open(source, statement_start(source, at), at)?;
    let called = source[..opened].ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_');
    if !source[opened..].starts_with('(') || called {
        return None;
    }
    // Its commas at depth one, up to where it closes.
    let (mut depth, mut commas, mut close) = (0, 0, None);
    for (i, c) in source[opened..].char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => {
                depth -= 1;
                if depth == 0 {
                    close = Some(opened + i);
                    break;
                }
            }
            ',' if depth == 1 => commas += 1,
            '\n' | ';' => break,
            _ => {}
        }
    }
    let close = close?;
    let coordinates = commas + 1;
    (coordinates != 1 && coordinates != 3).then(|| {
        Diagnostic::new(
            Code::PointArity,
            format!("a point has 3 coordinates, this one has {coordinates}"),
        )
        .with_primary(opened..close + 1, format!("{coordinates} coordinates"))
        .with_help("write (x, y, z); a point in a plane is (x, y, 0)")
    })
}

/// The help for a statement that ends where more was expected, after an
/// operator: the line may have been meant to go on.
pub fn continuation(source: &str, at: usize) -> Option<String> {
    let at_end = at >= source.len() || source[at..].starts_with(['\n', '\r', '#']);
    let before = source[..at].trim_end_matches([' ', '\t']);
    let op = before.chars().last().filter(|c| "+-*/^~=".contains(*c))?;
    at_end.then(|| {
        format!("the line ends after `{op}`: to continue the statement on the next line, end this line with `\\`")
    })
}
