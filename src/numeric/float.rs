//! The numbers eliminations and the certificates of policy iteration run in
//! ([`super::linear`], [`super::sound`]): `f64` for policy evaluation, double-double for
//! certificates, quad-double for a block that leaves after so many expected steps that
//! double-double's residuals, amplified by them, exceed the tolerance. One trait, so an
//! elimination or a certificate is one code in any of them.

use super::ddouble::DDouble;
use super::qdouble::QDouble;
use std::fmt::Debug;
use std::ops::{Add, Mul, Neg, Sub};

/// A floating-point number with a known error bound per operation.
pub trait Float:
    Copy
    + Default
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<Output = Self>
    + Mul<f64, Output = Self>
{
    /// Zero.
    const ZERO: Self;
    /// Relative error bound of one operation: a sum of `k` terms of magnitudes `m` is
    /// within `k * REL * m` of the exact sum.
    const REL: f64;
    /// Its name, for messages.
    const NAME: &'static str;
    /// The `f64` `x`, exactly.
    fn of(x: f64) -> Self;
    /// The leading component (the value's sign and magnitude).
    fn lead(self) -> f64;
    /// The nearest `f64`.
    fn to_f64(self) -> f64;
    /// The largest `f64` at most the value.
    fn round_down(self) -> f64;
    /// The smallest `f64` at least the value.
    fn round_up(self) -> f64;
    /// `1 / self`.
    fn recip(self) -> Self;
    /// The components, the leading one first (zeros past the type's width).
    fn parts(self) -> [f64; 4];
    /// The value of four `f64`, rounded to this type.
    fn of_parts(p: [f64; 4]) -> Self;
    /// `self + p * x`, the step of a dot product.
    #[inline]
    fn add_mul(self, p: f64, x: Self) -> Self {
        self + x * p
    }
    /// The larger of two values.
    fn max(self, o: Self) -> Self {
        if (self - o).lead() < 0.0 {
            o
        } else {
            self
        }
    }
    /// The smaller of two values.
    fn min(self, o: Self) -> Self {
        if (self - o).lead() > 0.0 {
            o
        } else {
            self
        }
    }
    /// As another of these types (rounded to its width).
    fn to<B: Float>(self) -> B {
        B::of_parts(self.parts())
    }
}

impl Float for f64 {
    const ZERO: f64 = 0.0;
    const REL: f64 = f64::EPSILON;
    const NAME: &'static str = "f64";
    fn of(x: f64) -> f64 {
        x
    }
    fn lead(self) -> f64 {
        self
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn round_down(self) -> f64 {
        self
    }
    fn round_up(self) -> f64 {
        self
    }
    fn recip(self) -> f64 {
        1.0 / self
    }
    fn parts(self) -> [f64; 4] {
        [self, 0.0, 0.0, 0.0]
    }
    fn of_parts(p: [f64; 4]) -> f64 {
        p[0] + (p[1] + (p[2] + p[3]))
    }
    fn max(self, o: f64) -> f64 {
        f64::max(self, o)
    }
    fn min(self, o: f64) -> f64 {
        f64::min(self, o)
    }
    fn to<B: Float>(self) -> B {
        B::of(self)
    }
}

impl Float for DDouble {
    const ZERO: DDouble = DDouble::ZERO;
    const REL: f64 = super::ddouble::REL;
    const NAME: &'static str = "double-double";
    fn of(x: f64) -> DDouble {
        DDouble::from(x)
    }
    fn lead(self) -> f64 {
        self.hi
    }
    fn to_f64(self) -> f64 {
        DDouble::to_f64(self)
    }
    fn round_down(self) -> f64 {
        DDouble::round_down(self)
    }
    fn round_up(self) -> f64 {
        DDouble::round_up(self)
    }
    fn recip(self) -> DDouble {
        DDouble::recip(self)
    }
    fn parts(self) -> [f64; 4] {
        [self.hi, self.lo, 0.0, 0.0]
    }
    fn of_parts(p: [f64; 4]) -> DDouble {
        p.iter().fold(DDouble::ZERO, |a, &v| a + DDouble::from(v))
    }
    fn max(self, o: DDouble) -> DDouble {
        DDouble::max(self, o)
    }
    fn min(self, o: DDouble) -> DDouble {
        DDouble::min(self, o)
    }
}

impl Float for QDouble {
    const ZERO: QDouble = QDouble::ZERO;
    const REL: f64 = super::qdouble::REL;
    const NAME: &'static str = "quad-double";
    fn of(x: f64) -> QDouble {
        QDouble::from(x)
    }
    fn lead(self) -> f64 {
        QDouble::lead(self)
    }
    fn to_f64(self) -> f64 {
        QDouble::to_f64(self)
    }
    fn round_down(self) -> f64 {
        QDouble::round_down(self)
    }
    fn round_up(self) -> f64 {
        QDouble::round_up(self)
    }
    fn recip(self) -> QDouble {
        QDouble::recip(self)
    }
    fn parts(self) -> [f64; 4] {
        QDouble::parts(self)
    }
    fn of_parts(p: [f64; 4]) -> QDouble {
        QDouble::of_parts(p)
    }
}
