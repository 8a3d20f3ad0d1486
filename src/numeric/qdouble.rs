//! Quad-double numbers (a value as the unevaluated sum of four `f64`, about 208 bits),
//! for the certificates of blocks that mix too slowly for double-double
//! ([`super::ddouble`]): a block leaving after 1e26 expected steps amplifies a residual
//! by 1e26, and double-double's residuals end near 1e-31, where quad-double's end near
//! 1e-60. Towers of 25 and 30 named blocks with a safety clause under `class` are such.
//!
//! Each operation forms its result exactly, as an expansion (Shewchuk 1997: a sum of
//! `f64` whose bits do not overlap, made with error-free sums and products), and keeps
//! its four leading components, each the largest component of the rest after Shewchuk's
//! `Compress` (which leaves the largest component within an ulp of the rest's value): so
//! the components fall by at least 2^-51 each and the error is below 2^-207 of the
//! result. A product of two quad-doubles leaves out the partial products below 2^-156
//! of the leading one's (under 2^-203 of the result in all), as Bailey's QD does. Written
//! by hand, like [`super::ddouble`]: no dependency of the project does more than
//! double-double, and these few operations need no more than the error-free
//! transformations.

use super::ddouble::{quick_two_sum as fast_two_sum, two_prod, two_sum};
use std::ops::{Add, Mul, Neg, Sub};

/// Four components of decreasing magnitude (zeros last), each below 2^-51 of the one
/// before.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QDouble {
    c: [f64; 4],
}

/// Relative error bound of one operation (2^-207 and 2^-203 above, rounded up
/// generously, as [`super::ddouble::REL`] is).
pub const REL: f64 = 1.0 / (1u128 << 100) as f64 / (1u128 << 100) as f64;

/// Room for the exact expansions of the operations: each term grown adds at most one
/// component, and a product grows the most terms, 16.
const ROOM: usize = 16;

/// An exact expansion being built: nonoverlapping components of increasing magnitude,
/// no zeros.
struct Expansion {
    e: [f64; ROOM],
    n: usize,
}

impl Expansion {
    fn new() -> Expansion {
        Expansion {
            e: [0.0; ROOM],
            n: 0,
        }
    }

    /// Adds `t` exactly (Shewchuk's Grow-Expansion, zeros eliminated).
    #[inline]
    fn grow(&mut self, t: f64) {
        if t == 0.0 {
            return;
        }
        let mut q = t;
        let mut k = 0;
        for i in 0..self.n {
            let (s, h) = two_sum(q, self.e[i]);
            if h != 0.0 {
                self.e[k] = h;
                k += 1;
            }
            q = s;
        }
        if q != 0.0 {
            self.e[k] = q;
            k += 1;
        }
        self.n = k;
    }

    /// Shewchuk's Compress, in place: the same value as a nonoverlapping expansion whose
    /// largest component is within an ulp of the value.
    fn compress(&mut self) {
        if self.n < 2 {
            return;
        }
        let m = self.n;
        let mut g = [0.0; ROOM];
        let mut bottom = m - 1;
        let mut q = self.e[m - 1];
        for i in (0..m - 1).rev() {
            let (s, small) = fast_two_sum(q, self.e[i]);
            if small != 0.0 {
                g[bottom] = s;
                bottom -= 1;
                q = small;
            } else {
                q = s;
            }
        }
        g[bottom] = q;
        let mut top = 0;
        for &gi in &g[bottom + 1..m] {
            let (s, small) = fast_two_sum(gi, q);
            if small != 0.0 {
                self.e[top] = small;
                top += 1;
            }
            q = s;
        }
        self.e[top] = q;
        self.n = top + 1;
        if q == 0.0 {
            self.n = top;
        }
    }

    /// The four leading components: each the largest of the rest once compressed.
    fn leading(&mut self) -> QDouble {
        let mut c = [0.0; 4];
        for v in &mut c {
            self.compress();
            if self.n == 0 {
                break;
            }
            self.n -= 1;
            *v = self.e[self.n];
        }
        QDouble { c }
    }
}

impl QDouble {
    /// Zero.
    pub const ZERO: QDouble = QDouble { c: [0.0; 4] };

    /// The `f64` `x`, exactly.
    pub fn from(x: f64) -> QDouble {
        QDouble {
            c: [x, 0.0, 0.0, 0.0],
        }
    }

    /// The components, the leading one first.
    pub fn parts(self) -> [f64; 4] {
        self.c
    }

    /// The value of `parts` (any four `f64`), rounded to a quad-double.
    pub fn of_parts(parts: [f64; 4]) -> QDouble {
        let mut e = Expansion::new();
        for p in parts {
            e.grow(p);
        }
        e.leading()
    }

    /// The leading component.
    pub fn lead(self) -> f64 {
        self.c[0]
    }

    /// The nearest `f64` (within an ulp).
    pub fn to_f64(self) -> f64 {
        self.c[0] + (self.c[1] + (self.c[2] + self.c[3]))
    }

    /// The largest `f64` at most the value.
    pub fn round_down(self) -> f64 {
        let mut v = self.to_f64();
        while (self - QDouble::from(v)).c[0] < 0.0 {
            v = v.next_down();
        }
        v
    }

    /// The smallest `f64` at least the value.
    pub fn round_up(self) -> f64 {
        let mut v = self.to_f64();
        while (self - QDouble::from(v)).c[0] > 0.0 {
            v = v.next_up();
        }
        v
    }

    /// `1 / self`: the `f64` quotient and four corrections by long division.
    pub fn recip(self) -> QDouble {
        let d = self.c[0];
        let mut q = [0.0; 5];
        let mut r = QDouble::from(1.0);
        for v in &mut q {
            *v = r.c[0] / d;
            r = r - self * *v;
        }
        let mut e = Expansion::new();
        for v in q.into_iter().rev() {
            e.grow(v);
        }
        e.leading()
    }
}

impl Add for QDouble {
    type Output = QDouble;
    fn add(self, b: QDouble) -> QDouble {
        let mut e = Expansion::new();
        for i in (0..4).rev() {
            e.grow(self.c[i]);
            e.grow(b.c[i]);
        }
        e.leading()
    }
}

impl Neg for QDouble {
    type Output = QDouble;
    fn neg(self) -> QDouble {
        QDouble {
            c: self.c.map(|v| -v),
        }
    }
}

impl Sub for QDouble {
    type Output = QDouble;
    fn sub(self, b: QDouble) -> QDouble {
        self + (-b)
    }
}

impl Mul<f64> for QDouble {
    type Output = QDouble;
    fn mul(self, b: f64) -> QDouble {
        let mut e = Expansion::new();
        for i in (0..4).rev() {
            let (p, err) = two_prod(self.c[i], b);
            e.grow(err);
            e.grow(p);
        }
        e.leading()
    }
}

impl Mul for QDouble {
    type Output = QDouble;
    fn mul(self, b: QDouble) -> QDouble {
        let (a, b) = (self.c, b.c);
        let mut e = Expansion::new();
        // Partial products of order 3 (no error term), then 2, 1 and 0 exactly.
        for i in 0..4 {
            e.grow(a[i] * b[3 - i]);
        }
        for k in (0..3).rev() {
            for i in 0..=k {
                let (p, err) = two_prod(a[i], b[k - i]);
                e.grow(err);
                e.grow(p);
            }
        }
        e.leading()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact sum of `terms` as an expansion, for comparison.
    fn exact(terms: &[f64]) -> Expansion {
        let mut e = Expansion::new();
        for &t in terms {
            e.grow(t);
        }
        e
    }

    /// `|x - sum(terms)|`, within f64 rounding of that difference.
    fn error(x: QDouble, terms: &[f64]) -> f64 {
        let mut e = exact(terms);
        for v in x.c {
            e.grow(-v);
        }
        e.compress();
        e.e[..e.n].iter().map(|v| v.abs()).sum()
    }

    #[test]
    fn sums_keep_what_double_double_loses() {
        // 1 + 2^-150 - 1 is 2^-150; 1 + 2^-100 + 2^-200 keeps all three apart (2^-190 +
        // 2^-200 would fit one component).
        let t = |k: i32| (2.0f64).powi(k);
        let x = QDouble::from(1.0) + QDouble::from(t(-150)) - QDouble::from(1.0);
        assert_eq!(x.to_f64(), t(-150));
        let y = QDouble::from(1.0) + QDouble::from(t(-100)) + QDouble::from(t(-200));
        assert_eq!(y.parts(), [1.0, t(-100), t(-200), 0.0]);
        assert_eq!((y - QDouble::from(1.0)).to_f64(), t(-100));
        let z = QDouble::from(t(-190)) + QDouble::from(t(-200));
        assert_eq!(z.parts(), [t(-190) + t(-200), 0.0, 0.0, 0.0]);
    }

    #[test]
    fn operations_within_their_bound() {
        // A fixed pseudo-random sequence over many magnitudes and both signs.
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let m = (seed >> 11) as f64 / (1u64 << 53) as f64;
            let k = (seed % 120) as i32 - 60;
            let sign = if seed & 1 == 1 { -1.0 } else { 1.0 };
            sign * m * (2.0f64).powi(k)
        };
        for _ in 0..2000 {
            let raw: Vec<f64> = (0..8).map(|_| next()).collect();
            let a = QDouble::of_parts([raw[0], raw[1] * 1e-17, raw[2] * 1e-34, raw[3] * 1e-51]);
            let b = QDouble::of_parts([raw[4], raw[5] * 1e-17, raw[6] * 1e-34, raw[7] * 1e-51]);
            let (aa, bb) = (a.parts(), b.parts());
            // Components fall by 2^-52 each.
            for w in aa.windows(2) {
                assert!(w[1].abs() <= w[0].abs() * (2.0f64).powi(-51), "{aa:?}");
            }
            let sum = a + b;
            let terms: Vec<f64> = aa.iter().chain(&bb).copied().collect();
            let mag: f64 = terms.iter().map(|v| v.abs()).sum();
            assert!(error(sum, &terms) <= REL * mag, "{a:?} + {b:?}");
            let p = raw[0];
            let prod = a * p;
            let pt: Vec<f64> = aa
                .iter()
                .flat_map(|&v| {
                    let (h, l) = two_prod(v, p);
                    [h, l]
                })
                .collect();
            assert!(
                error(prod, &pt) <= REL * (a.lead() * p).abs(),
                "{a:?} * {p}"
            );
            // a * (1 / a) = 1, and a * b against the exact product of the leading terms.
            if a.lead() != 0.0 {
                let one = a * a.recip() - QDouble::from(1.0);
                assert!(one.lead().abs() <= 8.0 * REL, "{a:?}: {one:?}");
            }
            let ab = a * b;
            let qt: Vec<f64> = (0..4)
                .flat_map(|i| {
                    (0..4).flat_map(move |j| {
                        let (h, l) = two_prod(aa[i], bb[j]);
                        [h, l]
                    })
                })
                .collect();
            assert!(
                error(ab, &qt) <= REL * (a.lead() * b.lead()).abs(),
                "{a:?} * {b:?}"
            );
        }
    }

    #[test]
    fn rounding_out_brackets_the_value() {
        let third = QDouble::from(1.0) * QDouble::from(3.0).recip();
        let (d, u) = (third.round_down(), third.round_up());
        assert!(d < u && u == d.next_up(), "{d} {u}");
        assert!((third - QDouble::from(d)).lead() > 0.0 && (third - QDouble::from(u)).lead() < 0.0);
        let exact = QDouble::from(0.5);
        assert_eq!((exact.round_down(), exact.round_up()), (0.5, 0.5));
        let below = QDouble::from(1.0) - QDouble::from((2.0f64).powi(-180));
        assert_eq!(
            (below.round_down(), below.round_up()),
            (1.0f64.next_down(), 1.0)
        );
    }
}
