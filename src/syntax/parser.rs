use super::ast::*;
use crate::diagnostic::{Code, Diagnostic, Span};
use pest::error::{ErrorVariant, InputLocation};
use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};
use pest::Parser;
use std::sync::OnceLock;

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/tpps.pest"]
struct TppsParser;

/// Deeper nesting than this is refused before parsing, so that no input can
/// exhaust the stack of the recursive parser or of later tree walks.
pub const MAX_NESTING: usize = 64;
/// Larger sources are refused: a solid is a handful of lines.
pub const MAX_SOURCE_BYTES: usize = 1 << 20;
/// Statements in one file.
pub const MAX_STATEMENTS: usize = 10_000;
/// Characters in one name.
pub const MAX_NAME: usize = 64;
/// Operators in one statement bound the depth of its expression tree, which
/// the parser and the checker walk recursively.
pub const MAX_OPERATORS: usize = 2000;

fn pratt() -> &'static PrattParser<Rule> {
    static PRATT: OnceLock<PrattParser<Rule>> = OnceLock::new();
    PRATT.get_or_init(|| {
        PrattParser::new()
            .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
            .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
            .op(Op::prefix(Rule::neg))
            .op(Op::infix(Rule::pow, Assoc::Right))
    })
}

/// Parses a solid file into its syntax tree, or one syntax diagnostic.
pub fn parse(source: &str) -> Result<File, Diagnostic> {
    check_limits(source)?;
    let mut pairs = TppsParser::parse(Rule::file, source).map_err(|e| syntax_error(source, e))?;
    let file = pairs.next().expect("the file rule always yields one pair");
    let long_name = file
        .clone()
        .into_inner()
        .flatten()
        .find(|p| p.as_rule() == Rule::ident && p.as_str().chars().count() > MAX_NAME);
    if let Some(name) = long_name {
        return Err(Diagnostic::new(
            Code::NameTooLong,
            format!(
                "a name is {} characters long, more than {MAX_NAME}",
                name.as_str().chars().count()
            ),
        )
        .with_primary(span_of(&name), "this name")
        .with_help("use a shorter name"));
    }
    let statements: Vec<Statement> = file
        .into_inner()
        .filter(|p| p.as_rule() != Rule::EOI)
        .map(statement)
        .collect();
    if let Some(extra) = statements.get(MAX_STATEMENTS) {
        let span = extra.name().span.clone();
        return Err(Diagnostic::new(
            Code::TooLarge,
            format!("the file has more than {MAX_STATEMENTS} statements"),
        )
        .with_primary(span, "the limit is reached here"));
    }
    Ok(File { statements })
}

fn check_limits(source: &str) -> Result<(), Diagnostic> {
    if source.len() > MAX_SOURCE_BYTES {
        return Err(Diagnostic::new(
            Code::TooLarge,
            format!(
                "the source is {} bytes, more than the limit of {MAX_SOURCE_BYTES}",
                source.len()
            ),
        )
        .with_primary(0..0, "file starts here"));
    }
    let mut depth = 0usize;
    let mut operators = 0usize;
    let mut in_comment = false;
    let mut previous = '\0';
    for (i, c) in source.char_indices() {
        let statement_ends = (c == '\n' && previous != '\\') || (c == ';' && !in_comment);
        previous = c;
        if c == '\n' {
            in_comment = false;
        }
        if statement_ends {
            operators = 0;
        }
        if in_comment {
            continue;
        }
        match c {
            '#' => in_comment = true,
            '/' if source[i + 1..].starts_with('/') => in_comment = true,
            '(' | '[' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(Diagnostic::new(
                        Code::TooDeep,
                        format!("brackets nest deeper than {MAX_NESTING} levels"),
                    )
                    .with_primary(i..i + 1, "too deep here")
                    .with_help("name an inner part (`s = ...`) and use the name"));
                }
            }
            ')' | ']' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if "+-*/^~".contains(c) {
            operators += 1;
            if operators > MAX_OPERATORS {
                return Err(Diagnostic::new(
                    Code::TooDeep,
                    format!("a statement has more than {MAX_OPERATORS} operators"),
                )
                .with_primary(i..i + 1, "limit reached here")
                .with_help("split the expression into named parts"));
            }
        }
    }
    Ok(())
}

fn describe(rule: &Rule) -> &'static str {
    match rule {
        Rule::EOI => "end of line",
        Rule::file | Rule::statement => "a statement",
        Rule::param_decl => "`param NAME in [lo, hi]`",
        Rule::solid_block | Rule::solid_call | Rule::solid_name => "`solid NAME { ... }`",
        Rule::solid_color => "`color (r, g, b)`",
        Rule::part_def => "`part NAME(a, b) { ... }`",
        Rule::repeat => "`for i in [lo, hi] { ... }`",
        Rule::solid_def => "a solid",
        Rule::import | Rule::import_path => "`import \"FILE\"`",
        Rule::import_kw => "`import`",
        Rule::top_level => "a statement",
        Rule::binding => "`NAME = expression`",
        Rule::expr | Rule::operand | Rule::primary => "an expression",
        Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::pow | Rule::infix => "an operator",
        Rule::neg | Rule::prefix => "`-`",
        Rule::complement => "`~`",
        Rule::call => "a function call",
        Rule::parens => "`(`",
        Rule::number => "a number",
        Rule::ident => "a name",
        Rule::separator => "end of line or `;`",
        Rule::WHITESPACE | Rule::COMMENT => "whitespace",
        Rule::solid_kw => "`solid`",
        Rule::color_kw => "`color`",
        Rule::part_kw => "`part`",
        Rule::for_kw => "`for`",
    }
}

fn syntax_error(source: &str, error: pest::error::Error<Rule>) -> Diagnostic {
    let at = match error.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    if let Some(hinted) = super::hints::hint(source, at) {
        return hinted;
    }
    if let Some(open) = unclosed_bracket(source, at) {
        let bracket = &source[open..open + 1];
        let close = if bracket == "(" { ")" } else { "]" };
        let diagnostic =
            Diagnostic::new(Code::Syntax, format!("syntax error: unclosed `{bracket}`"))
                .with_primary(open..open + 1, format!("this `{bracket}` is never closed"))
                .with_secondary(at..at, "the statement ends here");
        return match super::hints::continuation(source, at) {
            Some(help) => diagnostic.with_help(help),
            None => diagnostic.with_help(format!("add `{close}`")),
        };
    }
    let message = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let mut wanted: Vec<&str> = positives.iter().map(describe).collect();
            if wanted.contains(&"an expression") {
                wanted.retain(|w| *w != "`-`");
            }
            wanted.sort_unstable();
            wanted.dedup();
            match wanted.as_slice() {
                [] => "unexpected input".to_string(),
                [one] => format!("expected {one}"),
                [init @ .., last] => format!("expected {} or {last}", init.join(", ")),
            }
        }
        ErrorVariant::CustomError { message } => message.clone(),
    };
    let found = if at >= source.len() {
        "the file ends here".to_string()
    } else if source[at..].starts_with(['\n', '\r']) {
        "the line ends here".to_string()
    } else {
        message.clone()
    };
    let diagnostic = Diagnostic::new(Code::Syntax, format!("syntax error: {message}"))
        .with_primary(at..at + char_len_at(source, at), found);
    match super::hints::continuation(source, at) {
        Some(help) => diagnostic.with_help(help),
        None => diagnostic,
    }
}

/// Where a statement ends with a bracket still open, that bracket.
fn unclosed_bracket(source: &str, at: usize) -> Option<usize> {
    let at_end = at >= source.len() || source[at..].starts_with(['\n', '\r', ';']);
    if !at_end {
        return None;
    }
    let start = source[..at].rfind(['\n', ';']).map_or(0, |i| i + 1);
    super::hints::innermost_open(source, start, at)
}

/// Length of the character at `at`, so a label covers what was found there.
fn char_len_at(source: &str, at: usize) -> usize {
    match source[at..].chars().next() {
        None | Some('\n' | '\r') => 0,
        Some(c) => c.len_utf8(),
    }
}

fn span_of(pair: &Pair<Rule>) -> Span {
    let s = pair.as_span();
    s.start()..s.end()
}

fn ident(pair: Pair<Rule>) -> Ident {
    Ident {
        name: pair.as_str().to_string(),
        span: span_of(&pair),
    }
}

fn statement(pair: Pair<Rule>) -> Statement {
    let span = span_of(&pair);
    let rule = pair.as_rule();
    // The keywords are tokens of their own, so that `solidity = 1` is a
    // binding: they carry nothing.
    let mut inner = pair.into_inner().filter(|p| {
        !matches!(
            p.as_rule(),
            Rule::solid_kw | Rule::color_kw | Rule::part_kw | Rule::for_kw | Rule::import_kw
        )
    });
    let first = inner.next().expect("statement has a name");
    // A solid's name, and its counter in a repeat, come in one pair.
    let mut named = match first.as_rule() {
        Rule::solid_name => first.into_inner().collect(),
        _ => vec![first],
    };
    let name = ident(named.remove(0));
    let mut inner = named.into_iter().chain(inner);
    match rule {
        Rule::binding => Statement::Binding {
            name,
            value: expr(inner.next().expect("binding has a value")),
        },
        Rule::param_decl => Statement::Param {
            name,
            lo: expr(inner.next().expect("param has a lower bound")),
            hi: expr(inner.next().expect("param has an upper bound")),
            span,
        },
        Rule::solid_block | Rule::solid_call => {
            let (mut index, mut color, mut statements, mut call) = (None, None, Vec::new(), None);
            for p in inner {
                match p.as_rule() {
                    Rule::ident => index = Some(ident(p)),
                    Rule::solid_color => {
                        let value = p.into_inner().find(|p| p.as_rule() == Rule::expr);
                        color = Some(expr(value.expect("a colour")))
                    }
                    Rule::call => call = Some(primary(p)),
                    _ => statements.push(statement(p)),
                }
            }
            Statement::Solid {
                name,
                index,
                color,
                body: match call {
                    Some(call) => SolidBody::Call(call),
                    None => SolidBody::Block(statements),
                },
                span,
            }
        }
        Rule::part_def => {
            let mut params = Vec::new();
            let mut body = Vec::new();
            for p in inner {
                match p.as_rule() {
                    Rule::ident => params.push(ident(p)),
                    _ => body.push(statement(p)),
                }
            }
            Statement::Part {
                name,
                params,
                body,
                span,
            }
        }
        Rule::import => Statement::Import {
            name: Ident {
                name: name.name.trim_matches('"').to_string(),
                span: name.span,
            },
        },
        Rule::repeat => Statement::Repeat {
            name,
            lo: expr(inner.next().expect("a repeat has a start")),
            hi: expr(inner.next().expect("a repeat has an end")),
            body: inner.map(statement).collect(),
            span,
        },
        other => unreachable!("not a statement rule: {other:?}"),
    }
}

fn expr(pair: Pair<Rule>) -> Expr {
    pratt()
        .map_primary(operand)
        .map_prefix(|op, rhs| Expr {
            span: op.as_span().start()..rhs.span.end,
            kind: ExprKind::Negate(Box::new(rhs)),
        })
        .map_infix(|lhs, op, rhs| {
            let op = match op.as_rule() {
                Rule::add => BinaryOp::Add,
                Rule::sub => BinaryOp::Sub,
                Rule::mul => BinaryOp::Mul,
                Rule::div => BinaryOp::Div,
                Rule::pow => BinaryOp::Pow,
                other => unreachable!("not an infix rule: {other:?}"),
            };
            Expr {
                span: lhs.span.start..rhs.span.end,
                kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
            }
        })
        .parse(pair.into_inner())
}

/// An operand is `~`* followed by a primary; each `~` complements what follows.
fn operand(pair: Pair<Rule>) -> Expr {
    let mut complements = Vec::new();
    let mut primary_pair = None;
    for p in pair.into_inner() {
        if p.as_rule() == Rule::complement {
            complements.push(p.as_span().start());
        } else {
            primary_pair = Some(p);
        }
    }
    let mut e = primary(primary_pair.expect("operand has a primary"));
    for start in complements.into_iter().rev() {
        e = Expr {
            span: start..e.span.end,
            kind: ExprKind::Complement(Box::new(e)),
        };
    }
    e
}

fn primary(pair: Pair<Rule>) -> Expr {
    let span = span_of(&pair);
    let kind = match pair.as_rule() {
        // The grammar admits only digits, '.', 'e' and signs, so this parse
        // cannot fail; overflow gives infinity, which the checker reports.
        Rule::number => ExprKind::Number(pair.as_str().parse().unwrap_or(f64::INFINITY)),
        Rule::ident => ExprKind::Name(pair.as_str().to_string()),
        Rule::parens => {
            let mut inner: Vec<Expr> = pair.into_inner().map(expr).collect();
            if inner.len() == 1 {
                return inner.remove(0);
            }
            let z = inner.pop().expect("a point has z");
            let y = inner.pop().expect("a point has y");
            let x = inner.pop().expect("a point has x");
            ExprKind::Point(Box::new([x, y, z]))
        }
        Rule::call => {
            let mut it = pair.into_inner();
            let name = ident(it.next().expect("call has a name"));
            ExprKind::Call(name, it.map(expr).collect())
        }
        other => unreachable!("not a primary rule: {other:?}"),
    };
    Expr { kind, span }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oversized_source_is_refused() {
        let source = "#".repeat(MAX_SOURCE_BYTES + 1);
        assert_eq!(parse(&source).unwrap_err().code, Code::TooLarge);
    }

    #[test]
    fn long_operator_chains_are_refused_before_parsing() {
        let source = format!("M = {}u", "-".repeat(MAX_OPERATORS + 1));
        assert_eq!(parse(&source).unwrap_err().code, Code::TooDeep);
    }

    #[test]
    fn precedence_of_complement_and_power() {
        let shape = |src: &str| match parse(src).unwrap().statements.remove(0) {
            Statement::Binding { value, .. } => value,
            other => panic!("{other:?}"),
        };
        // ~u^2 is (1-u)^2: the complement sits under the power.
        match shape("x = ~u^2").kind {
            ExprKind::Binary(BinaryOp::Pow, base, _) => {
                assert!(matches!(base.kind, ExprKind::Complement(_)))
            }
            other => panic!("{other:?}"),
        }
        // -u^2 is -(u^2).
        assert!(matches!(shape("x = -u^2").kind, ExprKind::Negate(_)));
        // 2^3^2 is 2^(3^2).
        match shape("x = 2^3^2").kind {
            ExprKind::Binary(BinaryOp::Pow, _, e) => {
                assert!(matches!(e.kind, ExprKind::Binary(BinaryOp::Pow, ..)))
            }
            other => panic!("{other:?}"),
        }
    }
}
