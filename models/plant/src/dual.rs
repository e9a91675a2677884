//! Forward-mode automatic differentiation: a number with one directional derivative, so that
//! the directional derivatives of the FMU (fmi2GetDirectionalDerivative) come from the same
//! right-hand side as the simulation, exactly (no finite difference). Written here because
//! the physics needs only these few operations, generic over [`Number`], and the f64
//! instantiation must stay the simulation's code, operation for operation.
use std::ops::{Add, Div, Mul, Neg, Sub};

/// What the physics computes with: f64 for the simulation, [`Dual`] for its derivatives.
pub trait Number:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + Add<f64, Output = Self>
{
    fn constant(x: f64) -> Self;
    fn value(self) -> f64;
    fn abs(self) -> Self;
    /// Limited to [lo, hi]; where limited, the derivative is 0.
    fn clamp(self, lo: f64, hi: f64) -> Self;
    fn sin_cos(self) -> (Self, Self);
}

impl Number for f64 {
    #[inline(always)]
    fn constant(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        f64::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
}

/// A value and its derivative along one direction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dual {
    pub v: f64,
    pub d: f64,
}

impl Dual {
    pub fn new(v: f64, d: f64) -> Self {
        Dual { v, d }
    }
}

impl Number for Dual {
    fn constant(x: f64) -> Self {
        Dual { v: x, d: 0.0 }
    }
    fn value(self) -> f64 {
        self.v
    }
    fn abs(self) -> Self {
        if self.v < 0.0 {
            -self
        } else {
            self
        }
    }
    fn clamp(self, lo: f64, hi: f64) -> Self {
        if self.v > hi {
            Dual::constant(hi)
        } else if self.v < lo {
            Dual::constant(lo)
        } else {
            self
        }
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (Dual::new(s, c * self.d), Dual::new(c, -s * self.d))
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}
impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}
impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}
impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        Dual::new(self.v / o.v, (self.d * o.v - self.v * o.d) / (o.v * o.v))
    }
}
impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}
impl Mul<f64> for Dual {
    type Output = Dual;
    fn mul(self, k: f64) -> Dual {
        Dual::new(self.v * k, self.d * k)
    }
}
impl Add<f64> for Dual {
    type Output = Dual;
    fn add(self, k: f64) -> Dual {
        Dual::new(self.v + k, self.d)
    }
}
impl Mul<Dual> for f64 {
    type Output = Dual;
    fn mul(self, x: Dual) -> Dual {
        Dual::new(self * x.v, self * x.d)
    }
}
impl Add<Dual> for f64 {
    type Output = Dual;
    fn add(self, x: Dual) -> Dual {
        Dual::new(self + x.v, x.d)
    }
}
impl Sub<Dual> for f64 {
    type Output = Dual;
    fn sub(self, x: Dual) -> Dual {
        Dual::new(self - x.v, -x.d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rules_of_differentiation() {
        let x = Dual::new(2.0, 1.0);
        let y = x * x * 3.0 + 1.0; // 3x^2 + 1
        assert_eq!(y, Dual::new(13.0, 12.0));
        assert_eq!(Dual::constant(1.0) / (Dual::constant(1.0) / x), x); // (1/(1/x))' = 1
        let (s, c) = Dual::new(0.5, 2.0).sin_cos();
        assert_eq!((s.d, c.d), (2.0 * 0.5f64.cos(), -2.0 * 0.5f64.sin()));
        assert_eq!((-x).abs(), x);
        assert_eq!(
            Dual::new(20.0, 1.0).clamp(-16.0, 16.0),
            Dual::constant(16.0)
        );
        assert_eq!(Dual::new(3.0, 1.0).clamp(-16.0, 16.0).d, 1.0);
        assert_eq!((5.0 - x).d, -1.0);
    }
}
