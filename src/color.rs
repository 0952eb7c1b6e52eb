//! Colours as a user writes them outside a file (a flag, a page's field):
//! `R,G,B` on the scale a file's `color (r, g, b)` uses, components in
//! [0, 1], or `#rrggbb`, or a name. One parser, one scale.

/// Colours by name, as `#rrggbb` bytes.
pub const NAMES: [(&str, [u8; 3]); 12] = [
    ("copper", [205, 127, 50]),
    ("black", [0, 0, 0]),
    ("white", [255, 255, 255]),
    ("grey", [128, 128, 128]),
    ("gray", [128, 128, 128]),
    ("silver", [192, 192, 192]),
    ("red", [220, 50, 47]),
    ("orange", [240, 140, 30]),
    ("yellow", [235, 200, 40]),
    ("green", [60, 160, 70]),
    ("blue", [40, 100, 200]),
    ("purple", [130, 70, 170]),
];

/// A text that is not a colour.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ColorError {
    /// `#` not followed by six hex digits.
    #[error("`{0}` is not a colour `#rrggbb` with six hex digits")]
    Hex(String),
    /// Neither three numbers, nor `#rrggbb`, nor a name.
    #[error("`{0}` is not a colour: write R,G,B (each in 0..1, as a file's `color (r, g, b)`), #rrggbb, or one of {names}", names = name_list())]
    Unknown(String),
    /// Three numbers, one outside [0, 1].
    #[error("colour components lie in 0..1 (as a file's `color (r, g, b)`), got `{text}`{}", hex.as_ref().map_or(String::new(), |h| format!(": for bytes 0..255, write {h}")))]
    OutOfRange {
        /// The text given.
        text: String,
        /// The `#rrggbb` it means, where it reads as bytes 0..255.
        hex: Option<String>,
    },
}

fn name_list() -> String {
    NAMES.map(|(n, _)| n).join(", ")
}

/// Parses a colour into components in [0, 1].
pub fn parse(text: &str) -> Result<[f64; 3], ColorError> {
    let t = text.trim();
    if let Some((_, rgb)) = NAMES.iter().find(|(n, _)| n.eq_ignore_ascii_case(t)) {
        return Ok(from_bytes(*rgb));
    }
    if let Some(hex) = t.strip_prefix('#') {
        let byte = |k: usize| {
            hex.get(2 * k..2 * k + 2)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        };
        return match (hex.len(), byte(0), byte(1), byte(2)) {
            (6, Some(r), Some(g), Some(b)) => Ok(from_bytes([r, g, b])),
            _ => Err(ColorError::Hex(text.to_string())),
        };
    }
    let parts: Vec<f64> = t
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| ColorError::Unknown(text.to_string()))?;
    let [r, g, b] = parts[..] else {
        return Err(ColorError::Unknown(text.to_string()));
    };
    let rgb = [r, g, b];
    if rgb.iter().all(|c| (0.0..=1.0).contains(c)) {
        return Ok(rgb);
    }
    // Whole numbers up to 255 are most likely bytes, as other tools take.
    let bytes = rgb
        .iter()
        .all(|c| (0.0..=255.0).contains(c) && c.fract() == 0.0);
    Err(ColorError::OutOfRange {
        text: text.to_string(),
        hex: bytes.then(|| format!("#{:02x}{:02x}{:02x}", r as u8, g as u8, b as u8)),
    })
}

/// A [0, 1] colour channel as a byte, rounded as a unorm render target does.
pub fn to_byte(x: f64) -> u8 {
    // Adding a half and truncating rounds as `round` does for x ≥ 0,
    // without a call into libm per channel.
    (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

fn from_bytes(rgb: [u8; 3]) -> [f64; 3] {
    rgb.map(|c| c as f64 / 255.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each way of writing copper names the same colour; the reference is
    /// the bytes written out by hand, not the table.
    #[test]
    fn a_colour_is_one_colour_however_it_is_written() {
        let copper = [205.0 / 255.0, 127.0 / 255.0, 50.0 / 255.0];
        assert_eq!(parse("copper"), Ok(copper));
        assert_eq!(parse(" Copper "), Ok(copper));
        assert_eq!(parse("#cd7f32"), Ok(copper));
        assert_eq!(parse("0.25, 0.5,1"), Ok([0.25, 0.5, 1.0]));
    }

    #[test]
    fn bytes_and_nonsense_are_refused_with_what_to_write() {
        let bytes = parse("205,127,50").unwrap_err().to_string();
        assert!(
            bytes.contains("0..1") && bytes.contains("#cd7f32"),
            "{bytes}"
        );
        let over = parse("1.5,0,0").unwrap_err().to_string();
        assert!(over.contains("0..1") && !over.contains('#'), "{over}");
        assert!(matches!(parse("#12345"), Err(ColorError::Hex(_))));
        assert!(matches!(
            parse("nan,0,0"),
            Err(ColorError::OutOfRange { .. })
        ));
        let unknown = parse("mauve").unwrap_err().to_string();
        assert!(unknown.contains("copper"), "{unknown}");
    }
}
