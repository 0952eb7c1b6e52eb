//! Diagnostics as the terminal shows them, for a page: the colours and bold
//! of their SGR escape sequences as HTML, or the plain text without them.

/// The 16 terminal colours as HTML colours, darkened to read on the page's
/// light background.
const PALETTE: [&str; 16] = [
    "#000000", "#c4161c", "#2e7d32", "#a36a00", "#1f4fd1", "#a626a4", "#0b7f8a", "#555555",
    "#666666", "#e0201b", "#3a9d3a", "#b58900", "#2f6fed", "#c239b3", "#11a0ad", "#333333",
];

/// How text is drawn: bold, and a colour of [`PALETTE`].
#[derive(Clone, Copy, Default, PartialEq)]
struct Style {
    bold: bool,
    color: Option<usize>,
}

impl Style {
    /// The style after the SGR parameters `params` (`0`, `1`, `22`, `39`,
    /// `30`–`37`, `90`–`97`, `38;5;N`; others are ignored).
    fn apply(mut self, params: &str) -> Style {
        let codes: Vec<u32> = params.split(';').map(|p| p.parse().unwrap_or(0)).collect();
        let mut k = 0;
        while k < codes.len() {
            match codes[k] {
                0 => self = Style::default(),
                1 => self.bold = true,
                22 => self.bold = false,
                39 => self.color = None,
                c @ 30..=37 => self.color = Some((c - 30) as usize),
                c @ 90..=97 => self.color = Some((c - 90 + 8) as usize),
                38 if codes.get(k + 1) == Some(&5) => {
                    self.color = codes.get(k + 2).map(|&n| n as usize).filter(|&n| n < 16);
                    k += 2;
                }
                _ => {}
            }
            k += 1;
        }
        self
    }
}

/// The pieces of `ansi`: each run of text with its style. Escape sequences
/// other than SGR are dropped; so are carriage returns.
fn runs(ansi: &str) -> Vec<(Style, String)> {
    let mut runs: Vec<(Style, String)> = Vec::new();
    let mut style = Style::default();
    let mut rest = ansi;
    while !rest.is_empty() {
        if let Some(sequence) = rest.strip_prefix("\x1b[") {
            let end = sequence
                .find(|c: char| c.is_ascii_alphabetic())
                .unwrap_or(sequence.len());
            if sequence[end..].starts_with('m') {
                style = style.apply(&sequence[..end]);
            }
            rest = sequence.get(end + 1..).unwrap_or_default();
            continue;
        }
        if let Some(after) = rest.strip_prefix('\x1b') {
            rest = after;
            continue;
        }
        let next = rest.find('\x1b').filter(|&k| k > 0).unwrap_or(rest.len());
        let text: String = rest[..next].chars().filter(|&c| c != '\r').collect();
        match runs.last_mut() {
            Some((last, run)) if *last == style => run.push_str(&text),
            _ => runs.push((style, text)),
        }
        rest = &rest[next..];
    }
    runs
}

/// `ansi` without its escape sequences.
pub fn plain(ansi: &str) -> String {
    runs(ansi).into_iter().map(|(_, text)| text).collect()
}

/// `ansi` as HTML for a `<pre>`: the text escaped, each styled run a
/// `<span>`.
pub fn html(ansi: &str) -> String {
    runs(ansi)
        .into_iter()
        .map(|(style, text)| {
            let text = super::escape_html(&text);
            let mut css = Vec::new();
            if style.bold {
                css.push("font-weight:bold".to_string());
            }
            if let Some(c) = style.color {
                css.push(format!("color:{}", PALETTE[c]));
            }
            if css.is_empty() {
                text
            } else {
                format!("<span style=\"{}\">{text}</span>", css.join(";"))
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    /// codespan's colours and bold as the terminal gets them.
    #[test]
    fn colours_become_spans() {
        let ansi = "\x1b[0m\x1b[1m\x1b[38;5;9merror[E0001]\x1b[0m\x1b[1m: a < b\x1b[0m\r\n  \x1b[0m\x1b[36m│\x1b[0m x";
        assert_eq!(super::plain(ansi), "error[E0001]: a < b\n  │ x");
        assert_eq!(
            super::html(ansi),
            "<span style=\"font-weight:bold;color:#e0201b\">error[E0001]</span>\
             <span style=\"font-weight:bold\">: a &lt; b</span>\n  \
             <span style=\"color:#0b7f8a\">│</span> x"
        );
    }
}
