//! What the two methods share: a stage's sum, the weighted error norm, one attempted step
//! as the loop sees it, and the trait by which the loop takes either method.

use super::{Continuous, Rhs};

/// x + sum of a_j*k_j per component, summed from x in the order given: the stage just
/// computed comes last, so that only one multiply-add waits for it.
#[inline(always)]
pub(super) fn stage<const N: usize, const M: usize>(
    x: &[f64; N],
    terms: [(f64, &[f64; N]); M],
) -> [f64; N] {
    std::array::from_fn(|i| terms.iter().fold(x[i], |sum, (a, k)| sum + a * k[i]))
}

/// The square of the RMS norm of a step's error estimate `e(i)` per component, each weighted
/// with `atol + rtol*|x|` (the larger of the step's two ends): the step is acceptable if
/// <= 1. Squared, because the square root is needed only where the step size controller is
/// (its latency at the end of every step costs more than a tenth of the step).
#[inline(always)]
pub(super) fn weighted_mean_square<const N: usize>(
    x0: &[f64; N],
    x1: &[f64; N],
    rtol: f64,
    atol: &[f64; N],
    e: impl Fn(usize) -> f64,
) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        // The larger magnitude by one comparison (f64::max's care for NaN costs more, and a
        // NaN makes the norm NaN either way, which rejects the step).
        let (a, b) = (x0[i].abs(), x1[i].abs());
        let scaled = e(i) / (atol[i] + rtol * if a > b { a } else { b });
        sum += scaled * scaled;
    }
    sum / N as f64
}

/// One attempted step of an embedded pair, as the loop uses it: the state at its end, f there
/// (the next step's first stage: both methods are first same as last), the square of the
/// weighted RMS norm of its error estimate (acceptable if <= 1), and what the method's dense
/// output needs besides.
#[derive(Debug, Clone, Copy)]
pub struct Attempt<const N: usize, P> {
    pub x1: [f64; N],
    pub last: [f64; N],
    pub error_squared: f64,
    pub parts: P,
}

/// An embedded Runge-Kutta pair: one attempted step, its continuous extension, and the order
/// of its error estimate.
pub trait Pair<const N: usize> {
    /// What the dense output needs beyond the step's end.
    type Parts;
    type Dense: Continuous<N>;
    /// The order q of the error estimate's h^q (see [`super::control::next_step_size`]).
    const ORDER: i32;
    /// The step from `t` to `t + h` from `x` with `k1 = f(t, x)`, the error weighted with
    /// `atol + rtol*|x|`.
    fn attempt(
        f: &mut impl Rhs<N>,
        t: f64,
        x: &[f64; N],
        k1: &[f64; N],
        h: f64,
        rtol: f64,
        atol: &[f64; N],
    ) -> Attempt<N, Self::Parts>;
    /// The solution inside the step; only events need it, so it is built on demand.
    fn dense(step: &Attempt<N, Self::Parts>) -> Self::Dense;
}
