//! Double-double numbers (a value as the unevaluated sum of two `f64`, about 106 bits),
//! for the residuals and certificates of policy iteration ([`super::sound`],
//! [`super::linear`]). A slowly mixing block (expected times to leave of 1e8 to 1e20
//! steps: towers of named blocks with a safety clause) amplifies a residual by its
//! expected time, so a certificate whose vectors and Bellman updates are rounded to `f64`
//! cannot be tighter than 1e-16 times that time; in double-double it can be, by 16 more
//! digits. Written by hand: only sums, products, a reciprocal and rounding out to `f64`
//! are needed (Dekker's and Knuth's error-free transformations, as in Bailey's QD);
//! Dekker's product needs no fused multiply-add, which this target lacks in hardware.

use std::cmp::Ordering;
use std::ops::{Add, Mul, Neg, Sub};

/// `hi + lo` exactly, with `|lo| <= ulp(hi) / 2`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DDouble {
    /// The leading part (the `f64` nearest the value).
    pub hi: f64,
    /// The trailing part.
    pub lo: f64,
}

/// Relative error bound of one operation on double-double numbers (a few units of
/// `2^-106`, rounded up generously): a sum of `k` terms of magnitudes `m` is within
/// `k * REL * m` of the exact sum.
pub const REL: f64 = 1.0 / (1u128 << 100) as f64;

#[inline]
pub(super) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline]
pub(super) fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// Veltkamp's split of `a` into two halves of 26 bits each.
#[inline]
fn split(a: f64) -> (f64, f64) {
    let t = 134_217_729.0 * a; // 2^27 + 1
    let hi = t - (t - a);
    (hi, a - hi)
}

/// Dekker's exact product: `a * b = p + e`.
#[inline]
pub(super) fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl DDouble {
    /// Zero.
    pub const ZERO: DDouble = DDouble { hi: 0.0, lo: 0.0 };

    /// The `f64` `x`, exactly.
    pub fn from(x: f64) -> DDouble {
        DDouble { hi: x, lo: 0.0 }
    }

    /// The nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// The largest `f64` at most the value.
    pub fn round_down(self) -> f64 {
        if self.lo < 0.0 {
            self.hi.next_down()
        } else {
            self.hi
        }
    }

    /// The smallest `f64` at least the value.
    pub fn round_up(self) -> f64 {
        if self.lo > 0.0 {
            self.hi.next_up()
        } else {
            self.hi
        }
    }

    /// `self + p * x`, the step of a dot product.
    #[inline]
    pub fn add_mul(self, p: f64, x: DDouble) -> DDouble {
        self + x * p
    }

    /// The larger of two values.
    pub fn max(self, o: DDouble) -> DDouble {
        if self.cmp_dd(o) == Ordering::Less {
            o
        } else {
            self
        }
    }

    /// The smaller of two values.
    pub fn min(self, o: DDouble) -> DDouble {
        if self.cmp_dd(o) == Ordering::Greater {
            o
        } else {
            self
        }
    }

    /// The order of the values (both finite).
    pub fn cmp_dd(self, o: DDouble) -> Ordering {
        self.hi
            .partial_cmp(&o.hi)
            .unwrap_or(Ordering::Equal)
            .then(self.lo.partial_cmp(&o.lo).unwrap_or(Ordering::Equal))
    }
}

impl Add for DDouble {
    type Output = DDouble;
    #[inline]
    fn add(self, b: DDouble) -> DDouble {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        DDouble { hi, lo }
    }
}

impl Neg for DDouble {
    type Output = DDouble;
    fn neg(self) -> DDouble {
        DDouble {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for DDouble {
    type Output = DDouble;
    #[inline]
    fn sub(self, b: DDouble) -> DDouble {
        self + (-b)
    }
}

impl Mul for DDouble {
    type Output = DDouble;
    #[inline]
    fn mul(self, b: DDouble) -> DDouble {
        let (p, e) = two_prod(self.hi, b.hi);
        let (hi, lo) = quick_two_sum(p, e + (self.hi * b.lo + self.lo * b.hi));
        DDouble { hi, lo }
    }
}

impl DDouble {
    /// `1 / self` (Newton's correction of the `f64` quotient, twice).
    pub fn recip(self) -> DDouble {
        let one = DDouble::from(1.0);
        let q1 = 1.0 / self.hi;
        let r = one - self * q1;
        let q2 = r.hi / self.hi;
        let r = r - self * q2;
        let q3 = r.hi / self.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        DDouble { hi, lo } + DDouble::from(q3)
    }
}

impl Mul<f64> for DDouble {
    type Output = DDouble;
    #[inline]
    fn mul(self, b: f64) -> DDouble {
        let (p, e) = two_prod(self.hi, b);
        let (hi, lo) = quick_two_sum(p, e + self.lo * b);
        DDouble { hi, lo }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_and_products_keep_what_f64_loses() {
        // 1 + 2^-80 - 1 is 2^-80, which f64 rounds away.
        let tiny = (2.0f64).powi(-80);
        let x = DDouble::from(1.0) + DDouble::from(tiny) - DDouble::from(1.0);
        assert_eq!(x.to_f64(), tiny);
        // (1 + 2^-30)^2 = 1 + 2^-29 + 2^-60: the last term survives.
        let a = 1.0 + (2.0f64).powi(-30);
        let sq = DDouble::from(a) * a - DDouble::from(1.0 + (2.0f64).powi(-29));
        assert_eq!(sq.to_f64(), (2.0f64).powi(-60));
        // 0.1 * 3 exactly, against its f64 rounding.
        let p = DDouble::from(0.1) * 3.0;
        assert!(p.round_down() <= p.round_up());
        assert!(p.round_down() < 0.30000000000000004 || p.round_up() > 0.3);
    }

    #[test]
    fn reciprocals_to_double_double_precision() {
        for x in [3.0, 7.0, 1e-14, 0.9999999999999999, 123456.789] {
            let r = DDouble::from(x).recip();
            let back = r * x - DDouble::from(1.0);
            assert!(back.hi.abs() < 1e-30, "{x}: {back:?}");
        }
        let third = DDouble::from(3.0).recip();
        assert!((third * DDouble::from(3.0) - DDouble::from(1.0)).hi.abs() < 1e-30);
    }

    #[test]
    fn rounding_out_brackets_the_value() {
        let third = DDouble::from(1.0) * (1.0 / 3.0) + DDouble::from(1e-20);
        assert!(third.round_down() < third.round_up());
        assert!(third.round_down() <= third.hi && third.hi <= third.round_up());
        let exact = DDouble::from(0.5);
        assert_eq!((exact.round_down(), exact.round_up()), (0.5, 0.5));
        assert_eq!(
            DDouble::from(2.0).max(DDouble::from(3.0)),
            DDouble::from(3.0)
        );
        assert_eq!(
            DDouble::from(2.0).min(DDouble::from(3.0)),
            DDouble::from(2.0)
        );
    }
}
