//! The plane a section cuts the solid by, as the user writes it:
//! `a*x + b*y + c*z = d` (terms on either side, in any order).

use crate::geom::DVec3;
pub use crate::geom::{Plane, PlaneError};

/// A text that is not a section plane.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlaneSyntaxError {
    /// No `=`.
    #[error("`{0}` is not a plane: write it as a*x + b*y + c*z = d")]
    NoEquals(String),
    /// More than one `=`.
    #[error("`{0}` has more than one `=`")]
    SeveralEquals(String),
    /// A side that is not a sum of terms.
    #[error("{problem} in `{text}`")]
    Term {
        /// What is wrong, and where.
        problem: String,
        /// The whole text.
        text: String,
    },
    /// Terms that make no plane (`x = x + 1`).
    #[error(transparent)]
    Plane(#[from] PlaneError),
}

/// The section syntax lives with the sections; the plane is geometry's.
impl Plane {
    /// Parses `a*x + b*y + c*z = d`: sums of terms `k`, `k*x`, `kx` or `x`
    /// (x, y or z) on both sides of one `=`.
    pub fn parse(text: &str) -> Result<Plane, PlaneSyntaxError> {
        let mut parts = text.splitn(2, '=');
        let (left, right) = (parts.next().unwrap_or(""), parts.next());
        let Some(right) = right else {
            return Err(PlaneSyntaxError::NoEquals(text.to_string()));
        };
        if right.contains('=') {
            return Err(PlaneSyntaxError::SeveralEquals(text.to_string()));
        }
        let term = |problem| PlaneSyntaxError::Term {
            problem,
            text: text.to_string(),
        };
        let (l, r) = (
            linear(left, 0).map_err(term)?,
            linear(right, left.len() + 1).map_err(term)?,
        );
        // a·p + k = b·p + m  ⇔  (a − b)·p = m − k
        Ok(Plane::new(l.0 - r.0, r.1 - l.1)?)
    }
}

/// A sum of terms: the coefficients of x, y, z and the constant. `base` is
/// where the side starts in the whole text, for messages.
fn linear(side: &str, base: usize) -> Result<(DVec3, f64), String> {
    let chars: Vec<(usize, char)> = side.char_indices().collect();
    let mut i = 0;
    let skip = |i: &mut usize| {
        while *i < chars.len() && chars[*i].1.is_whitespace() {
            *i += 1;
        }
    };
    let at = |i: usize| base + chars.get(i).map_or(side.len(), |c| c.0) + 1;
    let (mut coefficients, mut constant) = (DVec3::ZERO, 0.0);
    let mut terms = 0;
    loop {
        skip(&mut i);
        let mut sign = 1.0;
        if terms > 0 || matches!(chars.get(i), Some((_, '+' | '-'))) {
            match chars.get(i) {
                Some((_, '+')) => i += 1,
                Some((_, '-')) => {
                    sign = -1.0;
                    i += 1;
                }
                None if terms > 0 => break,
                _ => return Err(format!("expected `+`, `-` or `=` at column {}", at(i))),
            }
            skip(&mut i);
        }
        let start = i;
        // A number: digits and points, with an exponent after the first.
        while let Some(&(_, c)) = chars.get(i) {
            let after_e = i > start && matches!(chars[i - 1].1, 'e' | 'E');
            let part = c.is_ascii_digit()
                || c == '.'
                || (matches!(c, 'e' | 'E') && i > start)
                || (matches!(c, '+' | '-') && after_e);
            if !part {
                break;
            }
            i += 1;
        }
        let number = if i > start {
            let digits: String = chars[start..i].iter().map(|c| c.1).collect();
            let value: f64 = digits
                .parse()
                .map_err(|_| format!("`{digits}` at column {} is not a number", at(start)))?;
            Some(value)
        } else {
            None
        };
        skip(&mut i);
        if number.is_some() && matches!(chars.get(i), Some((_, '*'))) {
            i += 1;
            skip(&mut i);
            if !matches!(chars.get(i), Some((_, 'x' | 'y' | 'z'))) {
                return Err(format!("expected x, y or z at column {}", at(i)));
            }
        }
        let axis = match chars.get(i) {
            Some((_, c @ ('x' | 'y' | 'z'))) => {
                i += 1;
                Some(*c as usize - 'x' as usize)
            }
            _ => None,
        };
        match (number, axis) {
            (None, None) => {
                return Err(format!("expected a number or x, y, z at column {}", at(i)))
            }
            (k, Some(a)) => coefficients[a] += sign * k.unwrap_or(1.0),
            (Some(k), None) => constant += sign * k,
        }
        terms += 1;
    }
    Ok((coefficients, constant))
}

#[cfg(test)]
mod tests {
    use super::Plane;
    use crate::geom::DVec3;

    #[test]
    fn planes_parse_to_unit_normals() {
        let p = Plane::parse("z = 0.3").unwrap();
        assert_eq!((p.normal, p.offset), (DVec3::Z, 0.3));
        let p = Plane::parse(" 3*x + 4y = 10 ").unwrap();
        assert_eq!((p.normal, p.offset), (DVec3::new(0.6, 0.8, 0.0), 2.0));
        // Terms on both sides, a constant on the left, a bare minus.
        let p = Plane::parse("1 - y = x + 2.5e-1").unwrap();
        let s = 0.5f64.sqrt();
        assert!((p.normal[0] + s).abs() < 1e-12 && (p.normal[1] + s).abs() < 1e-12);
        assert!((p.offset + 0.75 * s).abs() < 1e-12);
        assert_eq!(Plane::parse("-z = -1").unwrap().side(DVec3::Z * 2.0), -1.0);
    }

    #[test]
    fn bad_planes_say_what_is_wrong() {
        for (text, message) in [
            ("z", "a*x + b*y + c*z = d"),
            ("x = 1 = 2", "more than one"),
            ("2 = 3", "not 0"),
            ("x + = 1", "column 5"),
            ("x + w = 1", "column 5"),
            ("x 2 = 1", "column 3"),
            ("2* = 1", "x, y or z"),
            ("x = 1..2", "not a number"),
        ] {
            let e = Plane::parse(text).unwrap_err();
            assert!(e.to_string().contains(message), "{text}: {e}");
        }
    }
}
