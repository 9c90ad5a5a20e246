//! Exact rational numbers over `i128` with checked arithmetic.

use std::cmp::Ordering;
use std::fmt;

use super::ExprError;

/// An exact rational number `num / den`, always normalized: `den > 0`, `gcd(num, den) = 1`,
/// and zero is `0/1`. Because the representation is unique, derived equality and hashing
/// are value equality, which hash-consing relies on.
///
/// Every operation is checked: leaving the range of `i128` gives [`ExprError::Overflow`]
/// instead of wrapping. `i128::MIN` is never stored, so negation cannot overflow.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Rational {
    num: i128,
    den: i128,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    // Callers never pass i128::MIN, so abs() is safe.
    a = a.abs();
    b = b.abs();
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

fn overflow(operation: &'static str) -> ExprError {
    ExprError::Overflow { operation }
}

impl Rational {
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    pub const ONE: Rational = Rational { num: 1, den: 1 };
    pub const MINUS_ONE: Rational = Rational { num: -1, den: 1 };
    pub const TWO: Rational = Rational { num: 2, den: 1 };

    /// `num / den`, normalized. Errors on `den == 0` or on `i128::MIN` in either part.
    pub fn new(num: i128, den: i128) -> Result<Rational, ExprError> {
        if den == 0 {
            return Err(ExprError::DivisionByZero);
        }
        if num == i128::MIN || den == i128::MIN {
            return Err(overflow("rational construction"));
        }
        let g = gcd(num, den);
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        Ok(Rational { num: n, den: d })
    }

    /// The integer `n` (an `i64`, so it always fits).
    pub fn integer(n: i64) -> Rational {
        Rational {
            num: n as i128,
            den: 1,
        }
    }

    /// Numerator (carries the sign).
    pub fn numer(&self) -> i128 {
        self.num
    }

    /// Denominator (always positive).
    pub fn denom(&self) -> i128 {
        self.den
    }

    pub fn is_zero(&self) -> bool {
        self.num == 0
    }

    pub fn is_one(&self) -> bool {
        self.num == 1 && self.den == 1
    }

    pub fn is_integer(&self) -> bool {
        self.den == 1
    }

    pub fn is_negative(&self) -> bool {
        self.num < 0
    }

    /// The integer value if this is an integer that fits in `i64`.
    pub fn to_i64(&self) -> Option<i64> {
        if self.den == 1 {
            i64::try_from(self.num).ok()
        } else {
            None
        }
    }

    /// Nearest `f64` (exact for the small values that occur in models).
    pub fn to_f64(&self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// `-self`; cannot overflow because `i128::MIN` is never stored.
    pub fn neg(&self) -> Rational {
        Rational {
            num: -self.num,
            den: self.den,
        }
    }

    /// `|self|`.
    pub fn abs(&self) -> Rational {
        Rational {
            num: self.num.abs(),
            den: self.den,
        }
    }

    pub fn checked_add(&self, other: &Rational) -> Result<Rational, ExprError> {
        if self.den == 1 && other.den == 1 {
            // Integers (the common case): no gcd needed.
            return match self.num.checked_add(other.num) {
                Some(n) if n != i128::MIN => Ok(Rational { num: n, den: 1 }),
                _ => Err(overflow("addition")),
            };
        }
        let g = gcd(self.den, other.den);
        let (db, dd) = (self.den / g, other.den / g);
        let a = self.num.checked_mul(dd).ok_or(overflow("addition"))?;
        let c = other.num.checked_mul(db).ok_or(overflow("addition"))?;
        let n = a.checked_add(c).ok_or(overflow("addition"))?;
        let d = self.den.checked_mul(dd).ok_or(overflow("addition"))?;
        Rational::new(n, d).map_err(|_| overflow("addition"))
    }

    pub fn checked_sub(&self, other: &Rational) -> Result<Rational, ExprError> {
        self.checked_add(&other.neg())
    }

    pub fn checked_mul(&self, other: &Rational) -> Result<Rational, ExprError> {
        if self.is_zero() || other.is_zero() {
            return Ok(Rational::ZERO);
        }
        if self.den == 1 && other.den == 1 {
            return match self.num.checked_mul(other.num) {
                Some(n) if n != i128::MIN => Ok(Rational { num: n, den: 1 }),
                _ => Err(overflow("multiplication")),
            };
        }
        let g1 = gcd(self.num, other.den);
        let g2 = gcd(other.num, self.den);
        let n = (self.num / g1)
            .checked_mul(other.num / g2)
            .ok_or(overflow("multiplication"))?;
        let d = (self.den / g2)
            .checked_mul(other.den / g1)
            .ok_or(overflow("multiplication"))?;
        Rational::new(n, d).map_err(|_| overflow("multiplication"))
    }

    /// `1 / self`; errors on zero.
    pub fn checked_recip(&self) -> Result<Rational, ExprError> {
        if self.is_zero() {
            return Err(ExprError::DivisionByZero);
        }
        Rational::new(self.den, self.num)
    }

    pub fn checked_div(&self, other: &Rational) -> Result<Rational, ExprError> {
        self.checked_mul(&other.checked_recip()?)
    }

    /// `self^exp` for any integer exponent (`0^0 = 1`; `0^-n` is a division by zero).
    pub fn checked_pow(&self, exp: i32) -> Result<Rational, ExprError> {
        let base = if exp < 0 {
            self.checked_recip()?
        } else {
            *self
        };
        let mut e = exp.unsigned_abs();
        let mut result = Rational::ONE;
        let mut square = base;
        while e > 0 {
            if e & 1 == 1 {
                result = result.checked_mul(&square)?;
            }
            e >>= 1;
            if e > 0 {
                square = square.checked_mul(&square)?;
            }
        }
        Ok(result)
    }

    /// The exact square root if `self >= 0` is the square of a rational.
    pub fn exact_sqrt(&self) -> Option<Rational> {
        if self.num < 0 {
            return None;
        }
        let n = isqrt(self.num)?;
        let d = isqrt(self.den)?;
        Some(Rational { num: n, den: d })
    }
}

/// Exact integer square root of a non-negative perfect square, else `None`.
fn isqrt(v: i128) -> Option<i128> {
    if v < 0 {
        return None;
    }
    let mut r = (v as f64).sqrt() as i128;
    // Correct the floating estimate in both directions.
    while r > 0 && r.checked_mul(r).is_none_or(|sq| sq > v) {
        r -= 1;
    }
    while (r + 1).checked_mul(r + 1).is_some_and(|sq| sq <= v) {
        r += 1;
    }
    (r * r == v).then_some(r)
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Rational) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rational {
    /// Value order by exact cross multiplication; if a cross product would overflow
    /// (values near `i128::MAX`), by sign and then by the nearest `f64` values.
    fn cmp(&self, other: &Rational) -> Ordering {
        let lhs = self.num.checked_mul(other.den);
        let rhs = other.num.checked_mul(self.den);
        match (lhs, rhs) {
            (Some(l), Some(r)) => l.cmp(&r),
            // Extremely large values: fall back to the sign, then to floating comparison.
            _ => match self.num.signum().cmp(&other.num.signum()) {
                Ordering::Equal => self
                    .to_f64()
                    .partial_cmp(&other.to_f64())
                    .unwrap_or(Ordering::Equal),
                o => o,
            },
        }
    }
}

impl fmt::Display for Rational {
    /// `3`, `-1/2`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

impl From<i64> for Rational {
    fn from(n: i64) -> Rational {
        Rational::integer(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(n: i128, d: i128) -> Rational {
        Rational::new(n, d).unwrap()
    }

    #[test]
    fn normalizes_sign_and_gcd() {
        assert_eq!(r(2, -4), r(-1, 2));
        assert_eq!(r(0, -7), Rational::ZERO);
        assert_eq!(r(-6, -9).numer(), 2);
        assert_eq!(r(-6, -9).denom(), 3);
    }

    #[test]
    fn arithmetic_is_exact() {
        assert_eq!(r(1, 3).checked_add(&r(1, 6)).unwrap(), r(1, 2));
        assert_eq!(r(2, 3).checked_mul(&r(9, 4)).unwrap(), r(3, 2));
        assert_eq!(r(2, 3).checked_div(&r(4, 3)).unwrap(), r(1, 2));
        assert_eq!(r(-2, 3).checked_pow(3).unwrap(), r(-8, 27));
        assert_eq!(r(2, 3).checked_pow(-2).unwrap(), r(9, 4));
        assert_eq!(r(9, 4).exact_sqrt(), Some(r(3, 2)));
        assert_eq!(r(2, 1).exact_sqrt(), None);
        assert!(r(1, 3) < r(1, 2));
        assert!(r(-1, 2) < r(-1, 3));
    }

    #[test]
    fn errors_instead_of_panics() {
        assert_eq!(Rational::new(1, 0), Err(ExprError::DivisionByZero));
        assert_eq!(
            Rational::ZERO.checked_pow(-1),
            Err(ExprError::DivisionByZero)
        );
        let big = r(i128::MAX, 1);
        assert!(matches!(
            big.checked_add(&Rational::ONE),
            Err(ExprError::Overflow { .. })
        ));
        assert!(matches!(
            big.checked_mul(&Rational::TWO),
            Err(ExprError::Overflow { .. })
        ));
        assert!(matches!(
            Rational::new(i128::MIN, 1),
            Err(ExprError::Overflow { .. })
        ));
        // A result of exactly i128::MIN is refused too, so negation can never overflow.
        let most_negative = r(-i128::MAX, 1);
        assert!(matches!(
            most_negative.checked_add(&Rational::MINUS_ONE),
            Err(ExprError::Overflow { .. })
        ));
        let half_min = r(i128::MIN / 2, 1);
        assert!(matches!(
            half_min.checked_mul(&Rational::TWO),
            Err(ExprError::Overflow { .. })
        ));
    }
}
