//! The classical fourth-order method with a third-order solution embedded through its last
//! stage, order 4(3), with a cubic Hermite continuous extension.

use super::pair::{stage, weighted_mean_square, Attempt, Pair};
use super::{Continuous, Rhs};

/// What the fourth-order method's dense output needs beyond the step's end.
#[derive(Debug, Clone, Copy)]
pub struct Parts<const N: usize> {
    t: f64,
    h: f64,
    x0: [f64; N],
    k1: [f64; N],
}

/// The classical fourth-order method with a third-order solution embedded, 4(3), as [`Pair`].
pub struct RungeKutta43;

impl<const N: usize> Pair<N> for RungeKutta43 {
    type Parts = Parts<N>;
    type Dense = Hermite<N>;
    const ORDER: i32 = 4;

    /// One step of the classical fourth-order method (c = 0, 1/2, 1/2, 1; b = 1/6, 1/3, 1/3, 1/6)
    /// from `x` with `k1 = f(t, x)`, with the third-order solution b^ = (1/6, 1/3, 1/3, 0, 1/6)
    /// embedded through k5 = f(t + h, x1), first same as last: the error estimate is
    /// h (k4 - k5) / 6, of order h^4, weighted with `atol + rtol*|x|`.
    #[inline(always)]
    fn attempt(
        f: &mut impl Rhs<N>,
        t: f64,
        x: &[f64; N],
        k1: &[f64; N],
        h: f64,
        rtol: f64,
        atol: &[f64; N],
    ) -> Attempt<N, Parts<N>> {
        let k2 = f.eval(t + 0.5 * h, &stage(x, [(0.5 * h, k1)]));
        let k3 = f.eval(t + 0.5 * h, &stage(x, [(0.5 * h, &k2)]));
        let k4 = f.eval(t + h, &stage(x, [(h, &k3)]));
        let x1: [f64; N] = std::array::from_fn(|i| {
            x[i] + h * ((k1[i] + k4[i]) * (1.0 / 6.0) + (k2[i] + k3[i]) * (1.0 / 3.0))
        });
        let k5 = f.eval(t + h, &x1);
        let error_squared =
            weighted_mean_square(x, &x1, rtol, atol, |i| h * (1.0 / 6.0) * (k4[i] - k5[i]));
        Attempt {
            x1,
            last: k5,
            error_squared,
            parts: Parts {
                t,
                h,
                x0: *x,
                k1: *k1,
            },
        }
    }

    /// The cubic Hermite continuous extension.
    fn dense(s: &Attempt<N, Parts<N>>) -> Hermite<N> {
        Hermite {
            t: s.parts.t,
            h: s.parts.h,
            x0: s.parts.x0,
            x1: s.x1,
            f0: s.parts.k1,
            f1: s.last,
        }
    }
}

/// The cubic Hermite interpolant of a step from (t, x0, f0) to (t + h, x1, f1): third order,
/// as the fourth-order step's own; only events need it.
#[derive(Debug, Clone, Copy)]
pub struct Hermite<const N: usize> {
    t: f64,
    h: f64,
    x0: [f64; N],
    x1: [f64; N],
    f0: [f64; N],
    f1: [f64; N],
}

impl<const N: usize> Hermite<N> {
    pub fn at(&self, time: f64) -> [f64; N] {
        let s = ((time - self.t) / self.h).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        std::array::from_fn(|i| {
            h00 * self.x0[i] + h01 * self.x1[i] + self.h * (h10 * self.f0[i] + h11 * self.f1[i])
        })
    }
}

impl<const N: usize> Continuous<N> for Hermite<N> {
    fn at(&self, time: f64) -> [f64; N] {
        Hermite::at(self, time)
    }
}
