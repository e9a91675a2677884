//! Dormand and Prince's pair 5(4), with the continuous extension of Hairer, Norsett and
//! Wanner (Solving ODEs I, section II.6): the tableau and one attempted step.

use super::pair::{stage, weighted_mean_square, Attempt, Pair};
use super::{Continuous, Rhs};

/// Nodes c_i of the tableau.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
/// The fifth-order weights (also row 7: the method is first-same-as-last).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
/// Fifth- minus fourth-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
/// Coefficients of the continuous extension.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// What Dormand-Prince's dense output needs beyond the step's end.
#[derive(Debug, Clone, Copy)]
pub struct Parts<const N: usize> {
    t: f64,
    h: f64,
    x0: [f64; N],
    /// Stages 1, 3, 4, 5, 6 (stage 2 has weight 0 in the solution and the dense output).
    k: [[f64; N]; 5],
}

/// The continuous extension of one step: a polynomial in time over the step.
#[derive(Debug, Clone, Copy)]
pub struct Dense<const N: usize> {
    t: f64,
    h: f64,
    r: [[f64; N]; 5],
}

/// Dormand and Prince's pair 5(4), as [`Pair`].
pub struct DormandPrince54;

impl<const N: usize> Pair<N> for DormandPrince54 {
    type Parts = Parts<N>;
    type Dense = Dense<N>;
    const ORDER: i32 = 5;

    /// One Dormand-Prince step. `k1 = f(t, x)`; the error is weighted with `atol + rtol*|x|`.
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
        let k2 = f.eval(t + C[1] * h, &stage(x, [(h * A21, k1)]));
        let k3 = f.eval(t + C[2] * h, &stage(x, [(h * A31, k1), (h * A32, &k2)]));
        let k4 = f.eval(
            t + C[3] * h,
            &stage(x, [(h * A41, k1), (h * A42, &k2), (h * A43, &k3)]),
        );
        let k5 = f.eval(
            t + C[4] * h,
            &stage(
                x,
                [
                    (h * A51, k1),
                    (h * A52, &k2),
                    (h * A53, &k3),
                    (h * A54, &k4),
                ],
            ),
        );
        let k6 = f.eval(
            t + h,
            &stage(
                x,
                [
                    (h * A61, k1),
                    (h * A62, &k2),
                    (h * A63, &k3),
                    (h * A64, &k4),
                    (h * A65, &k5),
                ],
            ),
        );
        // The solution sums its increments before adding them to x: one rounding of x per step.
        let x1: [f64; N] = std::array::from_fn(|i| {
            x[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i])
        });
        let k7 = f.eval(t + h, &x1);
        let error_squared = weighted_mean_square(x, &x1, rtol, atol, |i| {
            h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])
        });
        Attempt {
            x1,
            last: k7,
            error_squared,
            parts: Parts {
                t,
                h,
                x0: *x,
                k: [*k1, k3, k4, k5, k6],
            },
        }
    }

    fn dense(s: &Attempt<N, Parts<N>>) -> Dense<N> {
        let Parts { t, h, x0, k } = &s.parts;
        let (h, [k1, k3, k4, k5, k6]) = (*h, k);
        let k7 = &s.last;
        let mut r = [[0.0; N]; 5];
        for i in 0..N {
            let diff = s.x1[i] - x0[i];
            let bspl = h * k1[i] - diff;
            r[0][i] = x0[i];
            r[1][i] = diff;
            r[2][i] = bspl;
            r[3][i] = diff - h * k7[i] - bspl;
            r[4][i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        Dense { t: *t, h, r }
    }
}

impl<const N: usize> Dense<N> {
    /// The solution at `t + theta*h`, 0 <= theta <= 1, to fourth order.
    pub fn at(&self, time: f64) -> [f64; N] {
        let th = ((time - self.t) / self.h).clamp(0.0, 1.0);
        let th1 = 1.0 - th;
        let r = &self.r;
        std::array::from_fn(|i| {
            r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])))
        })
    }
}

impl<const N: usize> Continuous<N> for Dense<N> {
    fn at(&self, time: f64) -> [f64; N] {
        Dense::at(self, time)
    }
}
