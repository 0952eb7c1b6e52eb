//! Interval arithmetic: every function of the language on closed intervals,
//! each result containing every value the function takes on its operands
//! (widened by a few ulps for f64 rounding). An interval that is not a
//! number (`NaN` ends) means "unknown": a domain edge inside the box.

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
}

impl Interval {
    /// Nothing known.
    pub const UNKNOWN: Interval = Interval {
        lo: f64::NAN,
        hi: f64::NAN,
    };
    /// Every real.
    pub const ALL: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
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
        }
    }

    /// The single value x.
    pub fn point(x: f64) -> Interval {
        if x.is_nan() {
            Interval::UNKNOWN
        } else {
            Interval { lo: x, hi: x }
        }
    }

    /// Whether anything is known.
    pub fn is_known(self) -> bool {
        !(self.lo.is_nan() || self.hi.is_nan())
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

    /// The values where `self` is clipped to the domain [lo, hi] of `f`
    /// (increasing there); unknown where it lies outside.
    fn within(self, lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> Interval {
        if !self.is_known() || self.hi < lo || self.lo > hi {
            return Interval::UNKNOWN;
        }
        let clipped = Interval {
            lo: self.lo.max(lo),
            hi: self.hi.min(hi),
        };
        // Part of the box is outside the domain: its values are NaN there.
        if self.lo < lo || self.hi > hi {
            return Interval::UNKNOWN;
        }
        clipped.increasing(f)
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
    /// varying: through exp(b ln a).
    fn real_pow(self, b: Interval) -> Interval {
        if !self.is_known() || !b.is_known() || self.lo < 0.0 {
            return Interval::UNKNOWN;
        }
        if self.lo == 0.0 {
            // 0^b is 0, 1 or ∞ by b's sign: leave it unknown unless b > 0.
            if b.lo <= 0.0 {
                return Interval::UNKNOWN;
            }
        }
        let ln = self.increasing(f64::ln);
        (ln * b).increasing(f64::exp)
    }

    /// The function `f` of one interval.
    pub fn unary(self, f: UnaryFn) -> Interval {
        match f {
            UnaryFn::Neg => Interval::new(-self.hi, -self.lo),
            UnaryFn::Sqrt => self.within(0.0, f64::INFINITY, f64::sqrt),
            UnaryFn::Exp => self.increasing(f64::exp),
            UnaryFn::Ln => {
                if self.is_known() && self.lo == 0.0 && self.hi > 0.0 {
                    Interval::new(f64::NEG_INFINITY, self.hi.ln())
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
                Interval::new(FRAC_PI_2 + up.lo, FRAC_PI_2 + up.hi)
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
        Interval::new(self.lo + o.lo, self.hi + o.hi)
    }
}

impl std::ops::Sub for Interval {
    type Output = Interval;
    fn sub(self, o: Interval) -> Interval {
        Interval::new(self.lo - o.hi, self.hi - o.lo)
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
    }
}

impl std::ops::Div for Interval {
    type Output = Interval;
    fn div(self, o: Interval) -> Interval {
        if !self.is_known() || !o.is_known() {
            return Interval::UNKNOWN;
        }
        if o.lo <= 0.0 && o.hi >= 0.0 {
            return Interval::ALL;
        }
        Interval::from_corners([
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        ])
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
}
