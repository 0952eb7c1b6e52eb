//! Interval arithmetic: every function of the language on closed intervals,
//! each result containing every value the function takes on its operands
//! (widened outward by a few ulps for f64 rounding).
//!
//! Each function knows its domain. Where an operand reaches partly outside
//! it (`sqrt` of [-0.02, 1]), the result bounds the values on the defined
//! part and is marked [`Interval::partial`]; the mark travels through every
//! later operation, so an enclosure says when the box holds points where M
//! is undefined. A pole inside the operand (`tan`, a division by an
//! interval holding 0, a negative power of one) gives an unbounded interval.
//! An interval that is not a number (`NaN` ends) means "undefined
//! throughout", or nothing known.

use super::{is_integer_exponent, BinaryFn, UnaryFn};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A closed interval [lo, hi] of reals; the ends may be infinite, and NaN
/// ends mean nothing is known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// The least value.
    pub lo: f64,
    /// The greatest value.
    pub hi: f64,
    /// Whether the function is undefined at some points of the operands'
    /// box: [lo, hi] bounds its values where it is defined.
    pub partial: bool,
}

impl Interval {
    /// Nothing known.
    pub const UNKNOWN: Interval = Interval {
        lo: f64::NAN,
        hi: f64::NAN,
        partial: false,
    };
    /// Every real.
    pub const ALL: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        partial: false,
    };

    /// [lo, hi], widened outward by a few ulps so that rounding in the
    /// operation that computed the ends cannot leave a value outside.
    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Interval::UNKNOWN;
        }
        Interval {
            lo: widen(lo, -1.0),
            hi: widen(hi, 1.0),
            partial: false,
        }
    }

    /// [lo, hi] exactly, not widened: a parameter's range, whose ends are
    /// its values (widening them would put sqrt(u) at u = 0 partly outside
    /// its domain).
    pub fn exact(lo: f64, hi: f64) -> Interval {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Interval::UNKNOWN;
        }
        Interval {
            lo,
            hi,
            partial: false,
        }
    }

    /// The single value x.
    pub fn point(x: f64) -> Interval {
        Interval::exact(x, x)
    }

    /// Whether anything is known.
    pub fn is_known(self) -> bool {
        !(self.lo.is_nan() || self.hi.is_nan())
    }

    /// Whether the interval is known, bounded and defined over the whole
    /// box: an enclosure a certified search can use as it is.
    pub fn is_sound(self) -> bool {
        self.is_known() && self.lo.is_finite() && self.hi.is_finite() && !self.partial
    }

    /// The middle of the interval.
    pub fn mid(self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// The largest magnitude of its values.
    pub fn mag(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// Whether it shares a point with `o`.
    pub fn meets(self, o: Interval) -> bool {
        self.lo <= o.hi && o.lo <= self.hi
    }

    /// The common part of two enclosures of one quantity (each holds it,
    /// so their intersection does); `self` where they do not meet (only
    /// through rounding).
    pub fn intersect(self, o: Interval) -> Interval {
        if !o.is_known() || !self.meets(o) {
            return self;
        }
        if !self.is_known() {
            return o;
        }
        Interval {
            lo: self.lo.max(o.lo),
            hi: self.hi.min(o.hi),
            partial: self.partial && o.partial,
        }
    }

    /// The least interval that holds both (nothing known where either is
    /// unknown).
    pub fn hull(self, o: Interval) -> Interval {
        if !self.is_known() || !o.is_known() {
            return Interval::UNKNOWN;
        }
        Interval {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
            partial: self.partial || o.partial,
        }
    }

    /// `self` marked partial where `either` operand was.
    fn marked(mut self, either: bool) -> Interval {
        self.partial |= either;
        self
    }

    fn from_corners(values: [f64; 4]) -> Interval {
        if values.iter().any(|v| v.is_nan()) {
            // 0 × ∞: the product may be anything.
            return Interval::ALL;
        }
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::new(lo, hi)
    }

    /// The values of a monotone increasing function.
    fn increasing(self, f: impl Fn(f64) -> f64) -> Interval {
        Interval::new(f(self.lo), f(self.hi))
    }

    /// The values of `f` (increasing on its domain [lo, hi]) on the part of
    /// `self` inside the domain, marked partial where `self` reaches
    /// outside it; unknown where it lies wholly outside.
    fn within(self, lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> Interval {
        if !self.is_known() || self.hi < lo || self.lo > hi {
            return Interval::UNKNOWN;
        }
        let clipped = Interval::exact(self.lo.max(lo), self.hi.min(hi));
        let outside = self.lo < lo || self.hi > hi;
        clipped.increasing(f).marked(outside)
    }

    /// sin over the interval: the extremes where a peak lies inside.
    fn sin(self) -> Interval {
        self.periodic(0.0, f64::sin)
    }

    /// cos(x) = sin(x + π/2): its peaks so, its ends' values from cos
    /// itself (the shifted sum rounds by more than the widening near a
    /// zero).
    fn cos(self) -> Interval {
        self.periodic(FRAC_PI_2, f64::cos)
    }

    /// `f`(x) = sin(x + shift): the ends' values of `f`, and ±1 where a
    /// peak of it lies within.
    fn periodic(self, shift: f64, f: fn(f64) -> f64) -> Interval {
        if !self.is_known() {
            return Interval::UNKNOWN;
        }
        if self.hi - self.lo >= TAU || !self.is_known() {
            return Interval::new(-1.0, 1.0);
        }
        let (a, b) = (self.lo + shift, self.hi + shift);
        let (sa, sb) = (f(self.lo), f(self.hi));
        let mut lo = sa.min(sb);
        let mut hi = sa.max(sb);
        // Peaks of sin at π/2 + 2kπ, troughs at −π/2 + 2kπ.
        let contains = |offset: f64| {
            let k = ((a - offset) / TAU).ceil();
            offset + k * TAU <= b
        };
        if contains(FRAC_PI_2) {
            hi = 1.0;
        }
        if contains(-FRAC_PI_2) {
            lo = -1.0;
        }
        Interval::new(lo.max(-1.0), hi.min(1.0))
    }

    fn tan(self) -> Interval {
        if !self.is_known() || self.hi - self.lo >= PI {
            return Interval::ALL;
        }
        // A pole at π/2 + kπ inside: every real.
        let k = ((self.lo - FRAC_PI_2) / PI).ceil();
        if FRAC_PI_2 + k * PI <= self.hi {
            return Interval::ALL;
        }
        self.increasing(f64::tan)
    }

    fn abs(self) -> Interval {
        if !self.is_known() {
            return Interval::UNKNOWN;
        }
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            Interval::new(-self.hi, -self.lo)
        } else {
            Interval::new(0.0, (-self.lo).max(self.hi))
        }
    }

    /// x^n for an integer n, by parity.
    fn powi(self, n: i32) -> Interval {
        if !self.is_known() {
            return Interval::UNKNOWN;
        }
        if n == 0 {
            return Interval::point(1.0);
        }
        if n < 0 {
            return Interval::point(1.0) / self.powi(-n);
        }
        let (a, b) = (self.lo.powi(n), self.hi.powi(n));
        if n % 2 == 1 || self.lo >= 0.0 {
            Interval::new(a, b)
        } else if self.hi <= 0.0 {
            Interval::new(b, a)
        } else {
            Interval::new(0.0, a.max(b))
        }
    }

    /// a^b for a non-negative base (NaN below zero, as the shaders), both
    /// varying: through exp(b ln a), over the base's part at or above zero
    /// (partial where it reaches below). A zero base with b ≤ 0 is a pole:
    /// ln's −∞ times b's zero or sign makes the result unbounded.
    fn real_pow(self, b: Interval) -> Interval {
        if !self.is_known() || !b.is_known() || self.hi < 0.0 {
            return Interval::UNKNOWN;
        }
        let base = Interval::exact(self.lo.max(0.0), self.hi);
        let ln = base.unary(UnaryFn::Ln);
        (ln * b).increasing(f64::exp).marked(self.lo < 0.0)
    }

    /// The function `f` of one interval.
    pub fn unary(self, f: UnaryFn) -> Interval {
        self.unary_of_defined(f).marked(self.partial)
    }

    fn unary_of_defined(self, f: UnaryFn) -> Interval {
        match f {
            UnaryFn::Neg => Interval::new(-self.hi, -self.lo),
            UnaryFn::Sqrt => self.within(0.0, f64::INFINITY, f64::sqrt),
            UnaryFn::Exp => self.increasing(f64::exp),
            UnaryFn::Ln => {
                if self.is_known() && self.lo <= 0.0 && self.hi > 0.0 {
                    // A pole at 0: unbounded below.
                    Interval::new(f64::NEG_INFINITY, self.hi.ln()).marked(self.lo < 0.0)
                } else {
                    self.within(0.0, f64::INFINITY, f64::ln)
                }
            }
            UnaryFn::Sin => self.sin(),
            UnaryFn::Cos => self.cos(),
            UnaryFn::Tan => self.tan(),
            UnaryFn::Asin => self.within(-1.0, 1.0, f64::asin),
            UnaryFn::Acos => {
                let up = Interval::new(-self.hi, -self.lo).within(-1.0, 1.0, f64::asin);
                Interval::new(FRAC_PI_2 + up.lo, FRAC_PI_2 + up.hi).marked(up.partial)
            }
            UnaryFn::Atan => self.increasing(f64::atan),
            UnaryFn::Abs => self.abs(),
            UnaryFn::Sign => {
                let s = |x: f64| UnaryFn::Sign.apply(x);
                self.increasing(s)
            }
        }
    }

    /// The function `f` of two intervals; `constant_exponent` tells an
    /// integer power (by parity) from a real one.
    pub fn binary(self, f: BinaryFn, o: Interval, constant_exponent: bool) -> Interval {
        self.binary_of_defined(f, o, constant_exponent)
            .marked(self.partial || o.partial)
    }

    fn binary_of_defined(self, f: BinaryFn, o: Interval, constant_exponent: bool) -> Interval {
        match f {
            BinaryFn::Add => self + o,
            BinaryFn::Sub => self - o,
            BinaryFn::Mul => self * o,
            BinaryFn::Div => self / o,
            BinaryFn::Pow if constant_exponent && o.lo == o.hi && is_integer_exponent(o.lo) => {
                self.powi(o.lo as i32)
            }
            BinaryFn::Pow | BinaryFn::RealPow => self.real_pow(o),
            BinaryFn::Atan2 => {
                if !self.is_known() || !o.is_known() {
                    Interval::UNKNOWN
                } else if o.lo > 0.0 {
                    // Right half-plane: atan(y/x), continuous.
                    (self / o).increasing(f64::atan)
                } else {
                    Interval::new(-PI, PI)
                }
            }
        }
    }
}

impl std::ops::Add for Interval {
    type Output = Interval;
    fn add(self, o: Interval) -> Interval {
        Interval::new(self.lo + o.lo, self.hi + o.hi).marked(self.partial || o.partial)
    }
}

impl std::ops::Sub for Interval {
    type Output = Interval;
    fn sub(self, o: Interval) -> Interval {
        Interval::new(self.lo - o.hi, self.hi - o.lo).marked(self.partial || o.partial)
    }
}

impl std::ops::Mul for Interval {
    type Output = Interval;
    fn mul(self, o: Interval) -> Interval {
        if !self.is_known() || !o.is_known() {
            return Interval::UNKNOWN;
        }
        Interval::from_corners([
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ])
        .marked(self.partial || o.partial)
    }
}

impl std::ops::Div for Interval {
    type Output = Interval;
    fn div(self, o: Interval) -> Interval {
        if !self.is_known() || !o.is_known() {
            return Interval::UNKNOWN;
        }
        if o.lo <= 0.0 && o.hi >= 0.0 {
            // A pole inside the divisor.
            return Interval::ALL.marked(self.partial || o.partial);
        }
        Interval::from_corners([
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        ])
        .marked(self.partial || o.partial)
    }
}

/// `x` moved outward (`direction` ±1) by four ulps of itself, or by the
/// least normal number at zero.
fn widen(x: f64, direction: f64) -> f64 {
    if !x.is_finite() {
        return x;
    }
    let step = (x.abs() * 4.0 * f64::EPSILON).max(f64::MIN_POSITIVE);
    x + direction * step
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contains(i: Interval, x: f64) -> bool {
        i.lo <= x && x <= i.hi
    }

    /// Every function's interval holds its values at points of the operand.
    #[test]
    fn intervals_contain_the_values() {
        let boxes = [
            (-3.0, -1.0),
            (-0.5, 0.7),
            (0.2, 2.5),
            (1.0, 7.0),
            (-7.0, 7.0),
        ];
        let unary = [
            UnaryFn::Neg,
            UnaryFn::Sqrt,
            UnaryFn::Exp,
            UnaryFn::Ln,
            UnaryFn::Sin,
            UnaryFn::Cos,
            UnaryFn::Tan,
            UnaryFn::Asin,
            UnaryFn::Acos,
            UnaryFn::Atan,
            UnaryFn::Abs,
            UnaryFn::Sign,
        ];
        for (lo, hi) in boxes {
            let i = Interval::new(lo, hi);
            for f in unary {
                let r = i.unary(f);
                for k in 0..=100 {
                    let x = lo + (hi - lo) * k as f64 / 100.0;
                    let y = f.apply(x);
                    if r.is_known() && y.is_finite() {
                        assert!(
                            contains(r, y),
                            "{f:?} on [{lo}, {hi}] at {x}: {y} not in {r:?}"
                        );
                    }
                }
            }
            for (blo, bhi) in boxes {
                let j = Interval::new(blo, bhi);
                for f in [
                    BinaryFn::Add,
                    BinaryFn::Sub,
                    BinaryFn::Mul,
                    BinaryFn::Div,
                    BinaryFn::Atan2,
                ] {
                    let r = i.binary(f, j, false);
                    for k in 0..=20 {
                        for m in 0..=20 {
                            let x = lo + (hi - lo) * k as f64 / 20.0;
                            let y = blo + (bhi - blo) * m as f64 / 20.0;
                            let v = f.apply(x, y);
                            if r.is_known() && v.is_finite() {
                                assert!(contains(r, v), "{f:?} at ({x}, {y}): {v} not in {r:?}");
                            }
                        }
                    }
                }
            }
            for n in [-3, -2, 0, 1, 2, 3, 4] {
                let r = i.binary(BinaryFn::Pow, Interval::point(n as f64), true);
                for k in 0..=100 {
                    let x = lo + (hi - lo) * k as f64 / 100.0;
                    let v = x.powi(n);
                    if r.is_known() && v.is_finite() {
                        assert!(contains(r, v), "^{n} at {x}: {v} not in {r:?}");
                    }
                }
            }
        }
    }

    /// Near a zero of cos, the ends' values come from cos itself.
    #[test]
    fn cos_keeps_its_sign_change() {
        let c = Interval::new(1.0, 1.570_796_326_794_896_8).unary(UnaryFn::Cos);
        assert!(c.lo <= 1.570_796_326_794_896_8f64.cos(), "{c:?}");
    }

    #[test]
    fn periodic_functions_find_their_peaks() {
        let s = Interval::new(0.0, 3.0).unary(UnaryFn::Sin);
        assert!(s.hi >= 1.0 && s.lo <= 0.0 && s.lo > -0.01);
        let c = Interval::new(3.0, 3.3).unary(UnaryFn::Cos);
        assert!(c.lo <= -1.0 && c.hi < -0.98);
    }

    /// An interval that says it is defined over the whole box (sound) is:
    /// wherever a function is undefined at a point of its operand (sqrt,
    /// ln, asin, acos below or beyond their domains), the result is marked
    /// partial (or unknown, where it is undefined throughout), and the mark
    /// survives the operations after it. The enclosure tree
    /// trusts a box's bounds (and inflates it) only where they are sound.
    #[test]
    fn leaving_the_domain_marks_the_interval_partial() {
        let unary = [UnaryFn::Sqrt, UnaryFn::Ln, UnaryFn::Asin, UnaryFn::Acos];
        for (lo, hi) in [
            (-3.0, -1.0),
            (-0.5, 0.7),
            (0.2, 0.9),
            (0.5, 2.5),
            (-7.0, 7.0),
        ] {
            for f in unary {
                let r = Interval::new(lo, hi).unary(f);
                let undefined = (0..=100)
                    .map(|k| f.apply(lo + (hi - lo) * k as f64 / 100.0))
                    .any(|y| y.is_nan());
                assert_eq!(r.is_sound(), !undefined, "{f:?} on [{lo}, {hi}]: {r:?}");
                let later = (r + Interval::point(1.0)).binary(
                    BinaryFn::Mul,
                    Interval::new(2.0, 3.0),
                    false,
                );
                assert_eq!(
                    later.is_sound(),
                    !undefined,
                    "{f:?} on [{lo}, {hi}], then + and *"
                );
            }
        }
        let half = Interval::new(-1.0, 4.0).unary(UnaryFn::Sqrt);
        assert!(half.partial && half.lo <= 0.0 && half.hi >= 2.0, "{half:?}");
        assert!(!half.is_sound());
        assert!(Interval::new(1.0, 4.0).unary(UnaryFn::Sqrt).is_sound());
    }
}
