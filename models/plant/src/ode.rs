//! Two embedded Runge-Kutta methods: Dormand and Prince's, order 5(4), with the continuous
//! extension of Hairer, Norsett and Wanner (Solving ODEs I, section II.6), and the classical
//! fourth-order method with a third-order solution embedded through its last stage, order
//! 4(3), with a cubic Hermite continuous extension; and [`integrate`], the loop of step control, rejection and event location over a
//! [`Hybrid`] system, which knows nothing of the model beyond that trait.
//!
//! Written here rather than taken from a crate because the plant needs, all at once: state
//! events located on the dense output with a change of the right-hand side after each, fixed-
//! size arrays with no allocation per step, and a step that can be rolled back whole.
//! The Rust ODE crates offer some of these, none all.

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

/// One attempted step from `t` to `t + h`: the new state, the derivative there (the next
/// step's first stage), the error estimate, and what the dense output needs.
#[derive(Debug, Clone, Copy)]
pub struct Step<const N: usize> {
    pub t: f64,
    pub h: f64,
    pub x1: [f64; N],
    /// f(t + h, x1).
    pub k7: [f64; N],
    /// The square of the weighted RMS norm of the local error estimate; the step is
    /// acceptable if <= 1.
    pub error_squared: f64,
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

impl<const N: usize> Step<N> {
    /// The dense output; only events need it, so it is built on demand.
    pub fn dense(&self) -> Dense<N> {
        let h = self.h;
        let [k1, k3, k4, k5, k6] = &self.k;
        let k7 = &self.k7;
        let mut r = [[0.0; N]; 5];
        for i in 0..N {
            let diff = self.x1[i] - self.x0[i];
            let bspl = h * k1[i] - diff;
            r[0][i] = self.x0[i];
            r[1][i] = diff;
            r[2][i] = bspl;
            r[3][i] = diff - h * k7[i] - bspl;
            r[4][i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        Dense { t: self.t, h, r }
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

/// x + sum of a_j*k_j per component, summed from x in the order given: the stage just
/// computed comes last, so that only one multiply-add waits for it.
#[inline(always)]
fn stage<const N: usize, const M: usize>(x: &[f64; N], terms: [(f64, &[f64; N]); M]) -> [f64; N] {
    std::array::from_fn(|i| terms.iter().fold(x[i], |sum, (a, k)| sum + a * k[i]))
}

/// A right-hand side f(t, x). Closures are one. Where the right-hand side is most of the work,
/// implement this on a struct with an `#[inline(always)]` `eval`: that puts the right-hand side
/// into the code of the stages, whereas LLVM keeps a closure's body a call through which every
/// stage's values pass in memory.
pub trait Rhs<const N: usize> {
    fn eval(&mut self, t: f64, x: &[f64; N]) -> [f64; N];
}

impl<const N: usize, F: FnMut(f64, &[f64; N]) -> [f64; N]> Rhs<N> for F {
    #[inline(always)]
    fn eval(&mut self, t: f64, x: &[f64; N]) -> [f64; N] {
        self(t, x)
    }
}

/// The square of the RMS norm of a step's error estimate `e(i)` per component, each weighted
/// with `atol + rtol*|x|` (the larger of the step's two ends): the step is acceptable if
/// <= 1. Squared, because the square root is needed only where the step size controller is
/// (its latency at the end of every step costs more than a tenth of the step).
#[inline(always)]
fn weighted_mean_square<const N: usize>(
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

/// One Dormand-Prince step. `k1 = f(t, x)`; the error is weighted with `atol + rtol*|x|`.
#[inline(always)]
pub fn step<const N: usize>(
    f: &mut impl Rhs<N>,
    t: f64,
    x: &[f64; N],
    k1: &[f64; N],
    h: f64,
    rtol: f64,
    atol: &[f64; N],
) -> Step<N> {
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
    Step {
        t,
        h,
        x1,
        k7,
        error_squared,
        x0: *x,
        k: [*k1, k3, k4, k5, k6],
    }
}

/// One step of the classical fourth-order method (c = 0, 1/2, 1/2, 1; b = 1/6, 1/3, 1/3, 1/6)
/// from `x` with `k1 = f(t, x)`, with the third-order solution b^ = (1/6, 1/3, 1/3, 0, 1/6)
/// embedded through k5 = f(t + h, x1), first same as last: the error estimate is
/// h (k4 - k5) / 6, of order h^4, weighted with `atol + rtol*|x|`.
#[inline(always)]
pub fn rk4_step<const N: usize>(
    f: &mut impl Rhs<N>,
    t: f64,
    x: &[f64; N],
    k1: &[f64; N],
    h: f64,
    rtol: f64,
    atol: &[f64; N],
) -> Rk4Step<N> {
    let k2 = f.eval(t + 0.5 * h, &stage(x, [(0.5 * h, k1)]));
    let k3 = f.eval(t + 0.5 * h, &stage(x, [(0.5 * h, &k2)]));
    let k4 = f.eval(t + h, &stage(x, [(h, &k3)]));
    let x1: [f64; N] = std::array::from_fn(|i| {
        x[i] + h * ((k1[i] + k4[i]) * (1.0 / 6.0) + (k2[i] + k3[i]) * (1.0 / 3.0))
    });
    let k5 = f.eval(t + h, &x1);
    let error_squared =
        weighted_mean_square(x, &x1, rtol, atol, |i| h * (1.0 / 6.0) * (k4[i] - k5[i]));
    Rk4Step {
        t,
        h,
        x0: *x,
        k1: *k1,
        x1,
        k5,
        error_squared,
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

/// The integration method of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dormand-Prince 5(4): seven right-hand sides per step where the inputs change, six where
    /// they do not.
    DormandPrince54,
    /// The classical fourth-order method with a third-order solution embedded, 4(3): five
    /// right-hand sides per step where the inputs change, four where they do not.
    RungeKutta43,
}

/// The step size after a step with weighted error `error`: the usual controller with safety
/// factor 0.9, growth at most 5 and shrinkage at most 0.2 per step.
pub fn next_step_size(h: f64, error: f64) -> f64 {
    // 0.9 * error^-0.2 >= 5 for error <= (0.9/5)^5: the common case of a small step needs no
    // powf.
    let factor = if error <= 0.000_188_956_8 {
        5.0
    } else {
        0.9 * error.powf(-0.2)
    };
    h * factor.clamp(0.2, 5.0)
}

/// [`next_step_size`] for a method whose error estimate is of order 3 (h^4): exponent -1/4.
pub fn next_step_size_4(h: f64, error: f64) -> f64 {
    // 0.9 * error^(-1/4) >= 5 for error <= (0.9/5)^4.
    let factor = if error <= 0.001_049_76 {
        5.0
    } else {
        0.9 / error.sqrt().sqrt()
    };
    h * factor.clamp(0.2, 5.0)
}

/// The first time in `[t0, t1]` where `g` changes sign from `g0 = g(t0)` to `g1 = g(t1)`,
/// by the Illinois variant of regula falsi, to within `tol` in time. The time returned is on
/// the side `g` has crossed to, where it has `g1`'s sign, never where it is still 0: the
/// system's event handling there must see the change (an axis at rest on a stop leaves it
/// when its torque has turned, not where it is exactly 0).
pub fn locate_root(
    mut g: impl FnMut(f64) -> f64,
    t0: f64,
    t1: f64,
    g0: f64,
    g1: f64,
    tol: f64,
) -> f64 {
    let crossed = |v: f64| {
        if g1 > 0.0 {
            v > 0.0
        } else if g1 < 0.0 {
            v < 0.0
        } else {
            v == 0.0
        }
    };
    let (mut a, mut b, mut ga, mut gb) = (t0, t1, g0, g1);
    let mut side = 0;
    for _ in 0..200 {
        if (b - a).abs() <= tol {
            break;
        }
        let mut m = (a * gb - b * ga) / (gb - ga);
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        let gm = g(m);
        if crossed(gm) {
            b = m;
            gb = gm;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = m;
            ga = gm;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    b
}

/// A system with modes for [`integrate`]: a right-hand side and event functions in the
/// current mode, and what happens at an event (a new mode, a jump of the state).
pub trait Hybrid<const N: usize, const E: usize> {
    /// What the right-hand side may precompute at the start of each step (the plant: sin and
    /// cos of its angle there, see [`crate::trig`]).
    type Local;

    /// The precomputation for a step that starts in `x`.
    fn local(&self, x: &[f64; N]) -> Self::Local;

    /// The precomputation for a step that starts in `x` after one that started with `previous`.
    #[inline(always)]
    fn local_after(&self, _previous: &Self::Local, x: &[f64; N]) -> Self::Local {
        self.local(x)
    }

    /// The derivative in the current mode at `x`, inside a step that started with `local`.
    fn derivative(&self, local: &Self::Local, x: &[f64; N]) -> [f64; N];

    /// The event functions in the current mode; an event is a sign change of one of them.
    fn events(&self, x: &[f64; N]) -> [f64; E];

    /// At an event at time `t`: make the mode consistent with `x`, which may be changed.
    fn on_event(&mut self, t: f64, x: &mut [f64; N]);

    /// The state after an accepted step without an event (the plant: tiny values to zero).
    #[inline(always)]
    fn after_step(&self, x: [f64; N]) -> [f64; N] {
        x
    }
}

/// The right-hand side of one step of a [`Hybrid`] system, inlined into the stages.
struct InStep<'a, S: Hybrid<N, E>, const N: usize, const E: usize> {
    system: &'a S,
    local: &'a S::Local,
}

impl<S: Hybrid<N, E>, const N: usize, const E: usize> Rhs<N> for InStep<'_, S, N, E> {
    #[inline(always)]
    fn eval(&mut self, _t: f64, x: &[f64; N]) -> [f64; N] {
        self.system.derivative(self.local, x)
    }
}

/// Where [`integrate`] ended, and what the next call may start from.
pub struct Integrated<const N: usize, L> {
    pub x: [f64; N],
    /// The step size the integrator proposes for its next step.
    pub h_next: f64,
    /// The precomputation at `x`.
    pub local: L,
    /// The derivative at `x` in the mode the integration ended in: the first stage of a next
    /// call with the same inputs.
    pub derivative: [f64; N],
}

/// Why [`integrate`] gave up; the system's state is then to be left as it was.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure<const N: usize> {
    TooManySteps { t: f64 },
    StepSizeTooSmall { h: f64, t: f64, x: [f64; N] },
    TooManyEvents { t: f64 },
    NonFinite { t_end: f64 },
}

impl<const N: usize> std::fmt::Display for Failure<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::TooManySteps { t } => {
                write!(f, "more than a million integrator steps before t = {t}")
            }
            Failure::StepSizeTooSmall { h, t, x } => write!(
                f,
                "the integrator's step size fell below {h:e} s at t = {t} (state {x:?})"
            ),
            Failure::TooManyEvents { t } => write!(
                f,
                "more than 10000 events in one step before t = {t}: the contact chatters"
            ),
            Failure::NonFinite { t_end } => {
                write!(f, "the state became non-finite before t = {t_end}")
            }
        }
    }
}

/// How [`integrate`] steps: the method, tolerances and the first step size.
pub struct Control<const N: usize> {
    pub method: Method,
    pub rtol: f64,
    pub atol: [f64; N],
    /// The step size to try first.
    pub h: f64,
}

/// A step's continuous extension.
pub trait Continuous<const N: usize> {
    /// The solution at `time` inside the step.
    fn at(&self, time: f64) -> [f64; N];
}

impl<const N: usize> Continuous<N> for Dense<N> {
    fn at(&self, time: f64) -> [f64; N] {
        Dense::at(self, time)
    }
}

impl<const N: usize> Continuous<N> for Hermite<N> {
    fn at(&self, time: f64) -> [f64; N] {
        Hermite::at(self, time)
    }
}

/// One attempted step of a method, as [`integrate`] uses it.
trait Attempt<const N: usize>: Sized {
    fn attempt(
        f: &mut impl Rhs<N>,
        t: f64,
        x: &[f64; N],
        k1: &[f64; N],
        h: f64,
        rtol: f64,
        atol: &[f64; N],
    ) -> Self;
    /// The square of the weighted RMS norm of the error estimate.
    fn error_squared(&self) -> f64;
    fn x1(&self) -> &[f64; N];
    /// f at the step's end: the next step's first stage (both methods are first same as
    /// last).
    fn last_stage(&self) -> &[f64; N];
    type Dense: Continuous<N>;
    /// The solution inside the step.
    fn dense(&self) -> Self::Dense;
    fn next_step_size(h: f64, error: f64) -> f64;
    /// The order q of the error estimate's h^q: `next_step_size` grows the step by
    /// 0.9 error^(-1/q), by 5 at most.
    const ORDER: i32;
    /// Whether `next_step_size(h, error)` may exceed `proposed`, for `proposed >= h` (step
    /// sizes below 1e15 s), from the square of `error`: false only where it certainly does
    /// not. Multiplications only, so that the usual last step of a doStep, whose proposal
    /// rarely grows, skips the controller's roots and division.
    #[inline(always)]
    fn may_exceed(h: f64, error_squared: f64, proposed: f64) -> bool {
        // 0.9 error^(-1/q) h > proposed, squared (0.81^q error^-2 > (proposed/h)^2q).
        let (p, hh) = (
            (proposed * proposed).powi(Self::ORDER),
            (h * h).powi(Self::ORDER),
        );
        proposed < 5.0 * h && error_squared * p < 0.81f64.powi(Self::ORDER) * hh * MARGIN
    }
}

impl<const N: usize> Attempt<N> for Step<N> {
    #[inline(always)]
    fn attempt(
        f: &mut impl Rhs<N>,
        t: f64,
        x: &[f64; N],
        k1: &[f64; N],
        h: f64,
        rtol: f64,
        atol: &[f64; N],
    ) -> Self {
        step(f, t, x, k1, h, rtol, atol)
    }
    #[inline(always)]
    fn error_squared(&self) -> f64 {
        self.error_squared
    }
    #[inline(always)]
    fn x1(&self) -> &[f64; N] {
        &self.x1
    }
    #[inline(always)]
    fn last_stage(&self) -> &[f64; N] {
        &self.k7
    }
    type Dense = Dense<N>;
    fn dense(&self) -> Dense<N> {
        Step::dense(self)
    }
    #[inline(always)]
    fn next_step_size(h: f64, error: f64) -> f64 {
        next_step_size(h, error)
    }
    const ORDER: i32 = 5;
}

/// Slack of [`Attempt::may_exceed`]'s comparisons for their rounding.
const MARGIN: f64 = 1.0 + 1e-9;

/// One attempted step of the classical fourth-order method from `t` to `t + h`: the new state,
/// f there (the next step's first stage), the error estimate, and what the dense output needs.
#[derive(Debug, Clone, Copy)]
pub struct Rk4Step<const N: usize> {
    pub t: f64,
    pub h: f64,
    pub x0: [f64; N],
    pub k1: [f64; N],
    pub x1: [f64; N],
    /// f(t + h, x1).
    pub k5: [f64; N],
    /// The square of the weighted RMS norm of the local error estimate; the step is
    /// acceptable if <= 1.
    pub error_squared: f64,
}

impl<const N: usize> Rk4Step<N> {
    /// The cubic Hermite continuous extension; only events need it.
    pub fn dense(&self) -> Hermite<N> {
        Hermite {
            t: self.t,
            h: self.h,
            x0: self.x0,
            x1: self.x1,
            f0: self.k1,
            f1: self.k5,
        }
    }
}

impl<const N: usize> Attempt<N> for Rk4Step<N> {
    #[inline(always)]
    fn attempt(
        f: &mut impl Rhs<N>,
        t: f64,
        x: &[f64; N],
        k1: &[f64; N],
        h: f64,
        rtol: f64,
        atol: &[f64; N],
    ) -> Self {
        rk4_step(f, t, x, k1, h, rtol, atol)
    }
    #[inline(always)]
    fn error_squared(&self) -> f64 {
        self.error_squared
    }
    #[inline(always)]
    fn x1(&self) -> &[f64; N] {
        &self.x1
    }
    #[inline(always)]
    fn last_stage(&self) -> &[f64; N] {
        &self.k5
    }
    type Dense = Hermite<N>;
    fn dense(&self) -> Hermite<N> {
        Rk4Step::dense(self)
    }
    #[inline(always)]
    fn next_step_size(h: f64, error: f64) -> f64 {
        next_step_size_4(h, error)
    }
    const ORDER: i32 = 4;
}

/// Integrates `system` from `x` at `t0` to `t_end` with steps of `control.method`, locating
/// each event on the step's continuous extension and letting the system handle it there.
/// `local` is the system's precomputation at `x`, and `derivative` the derivative there if the
/// caller has it (both may come from the previous call: its [`Integrated`]).
#[inline(always)]
pub fn integrate<S: Hybrid<N, E>, const N: usize, const E: usize>(
    system: &mut S,
    t0: f64,
    t_end: f64,
    start: Start<N, S::Local>,
    control: &Control<N>,
) -> Result<Integrated<N, S::Local>, Failure<N>> {
    match control.method {
        Method::DormandPrince54 => {
            integrate_with::<Step<N>, S, N, E>(system, t0, t_end, start, control)
        }
        Method::RungeKutta43 => {
            integrate_with::<Rk4Step<N>, S, N, E>(system, t0, t_end, start, control)
        }
    }
}

/// Where [`integrate`] starts: the state, the system's precomputation there, and the
/// derivative there if the caller knows it.
pub struct Start<const N: usize, L> {
    pub x: [f64; N],
    pub local: L,
    pub derivative: Option<[f64; N]>,
}

#[inline(always)]
fn integrate_with<A: Attempt<N>, S: Hybrid<N, E>, const N: usize, const E: usize>(
    system: &mut S,
    t0: f64,
    t_end: f64,
    start: Start<N, S::Local>,
    control: &Control<N>,
) -> Result<Integrated<N, S::Local>, Failure<N>> {
    let (rtol, atol) = (control.rtol, &control.atol);
    let Start {
        mut x,
        mut local,
        derivative,
    } = start;
    let mut t = t0;
    let mut k1 = derivative.unwrap_or_else(|| system.derivative(&local, &x));
    let mut h_proposed = control.h;
    let (mut n_steps, mut n_events) = (0u32, 0u32);
    let end_slack = 1e-14 * t_end.abs().max(1.0);
    while t_end - t > end_slack {
        let remaining = t_end - t;
        let last = h_proposed >= remaining;
        let h = if last { remaining } else { h_proposed };
        let s = A::attempt(
            &mut InStep {
                system: &*system,
                local: &local,
            },
            t,
            &x,
            &k1,
            h,
            rtol,
            atol,
        );
        n_steps += 1;
        if n_steps > 1_000_000 {
            return Err(Failure::TooManySteps { t });
        }
        // NaN counts as a failed step.
        let error_squared = s.error_squared();
        let accepted = error_squared <= 1.0;
        if !accepted {
            let error = error_squared.sqrt();
            h_proposed = if error.is_finite() {
                A::next_step_size(h, error)
            } else {
                0.2 * h
            };
            if h_proposed < 1e-13 * t.abs().max(1.0) {
                return Err(Failure::StepSizeTooSmall {
                    h: h_proposed,
                    t,
                    x,
                });
            }
            continue;
        }
        // The last step of a call keeps the larger proposal: a step shortened to end there
        // does not shrink the next.
        h_proposed = if !last {
            A::next_step_size(h, error_squared.sqrt())
        } else if A::may_exceed(h, error_squared, h_proposed) {
            h_proposed.max(A::next_step_size(h, error_squared.sqrt()))
        } else {
            h_proposed
        };
        let t1 = if last { t_end } else { t + h };
        // The earliest sign change of an event function inside the step, if any.
        let g0 = system.events(&x);
        let g1 = system.events(s.x1());
        let crosses = |i: usize| (g0[i] < 0.0 && g1[i] >= 0.0) || (g0[i] > 0.0 && g1[i] <= 0.0);
        if !(0..E).any(crosses) {
            x = system.after_step(*s.x1());
            t = t1;
            k1 = *s.last_stage();
            local = system.local_after(&local, &x);
            continue;
        }
        let dense = s.dense();
        let mut first = t1;
        for i in (0..E).filter(|i| crosses(*i)) {
            let g = |time: f64| system.events(&dense.at(time))[i];
            let te = locate_root(g, t, t1, g0[i], g1[i], 1e-14 * t1.abs().max(1.0));
            first = first.min(te);
        }
        if first < t1 {
            x = dense.at(first);
            t = first;
        } else {
            x = *s.x1();
            t = t1;
        }
        system.on_event(t, &mut x);
        local = system.local(&x);
        k1 = system.derivative(&local, &x);
        n_events += 1;
        if n_events > 10_000 {
            return Err(Failure::TooManyEvents { t });
        }
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(Failure::NonFinite { t_end });
    }
    Ok(Integrated {
        x,
        h_next: h_proposed,
        local,
        derivative: k1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x' = -x + sin(t) from x(0) = 1, exact: 1.5 e^-t + (sin t - cos t)/2.
    fn exact(t: f64) -> f64 {
        1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos())
    }

    #[test]
    fn fifth_order_convergence_and_dense_output() {
        let mut f = |t: f64, x: &[f64; 1]| [-x[0] + t.sin()];
        let mut errors = vec![];
        for n in [10, 20, 40] {
            let h = 1.0 / n as f64;
            let (mut t, mut x) = (0.0, [1.0]);
            let mut k1 = f(t, &x);
            let mut worst_dense: f64 = 0.0;
            for _ in 0..n {
                let s = step(&mut f, t, &x, &k1, h, 1e-10, &[1e-10]);
                let mid = t + 0.37 * h;
                worst_dense = worst_dense.max((s.dense().at(mid)[0] - exact(mid)).abs());
                t += h;
                x = s.x1;
                k1 = s.k7;
            }
            errors.push((x[0] - exact(1.0)).abs());
            assert!(worst_dense < 1e-6, "dense output error {worst_dense}");
        }
        // Halving h divides the global error by about 2^5 = 32.
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                ratio > 25.0 && ratio < 40.0,
                "order ratio {ratio} from {errors:?}"
            );
        }
    }

    #[test]
    fn fourth_order_convergence_third_order_estimate_and_hermite_dense_output() {
        let mut f = |t: f64, x: &[f64; 1]| [-x[0] + t.sin()];
        let mut errors = vec![];
        let mut estimates = vec![];
        for n in [10, 20, 40] {
            let h = 1.0 / n as f64;
            let (mut t, mut x) = (0.0, [1.0]);
            let mut k1 = f(t, &x);
            let mut worst_dense: f64 = 0.0;
            let mut largest_estimate: f64 = 0.0;
            for _ in 0..n {
                let s = rk4_step(&mut f, t, &x, &k1, h, 0.0, &[1.0]);
                let (x1, k5, error, d) = (s.x1, s.k5, s.error_squared.sqrt(), s.dense());
                for theta in [0.0, 0.37, 1.0] {
                    let at = t + theta * h;
                    worst_dense = worst_dense.max((d.at(at)[0] - exact(at)).abs());
                }
                largest_estimate = largest_estimate.max(error);
                t += h;
                x = x1;
                k1 = k5;
            }
            errors.push((x[0] - exact(1.0)).abs());
            estimates.push(largest_estimate);
            assert!(worst_dense < 1e-5, "dense output error {worst_dense}");
        }
        // Halving h divides the global error by about 2^4 = 16, and the error estimate (the
        // third-order solution's local error; with atol 1 the plain difference) by 2^4 too.
        for (e, what, (lo, hi)) in [
            (&errors, "global error", (13.0, 19.0)),
            (&estimates, "estimate", (13.0, 19.0)),
        ] {
            for w in e.windows(2) {
                let ratio = w[0] / w[1];
                assert!(ratio > lo && ratio < hi, "{what} ratio {ratio} from {e:?}");
            }
        }
    }

    #[test]
    fn may_exceed_is_false_only_where_the_controller_proposes_no_more() {
        fn check<A: Attempt<1>>() {
            let (mut exceeds, mut skipped) = (0, 0);
            for i in 0..400 {
                let error = 1e-6 * 1.05f64.powi(i); // 1e-6 .. 3e2
                for j in 0..120 {
                    let h = 1e-3;
                    let proposed = h * 1.015f64.powi(j); // h .. 6 h
                    let next = A::next_step_size(h, error);
                    if A::may_exceed(h, error * error, proposed) {
                        exceeds += usize::from(next > proposed);
                    } else {
                        assert!(next <= proposed, "{error} {proposed}: {next}");
                        skipped += 1;
                    }
                }
            }
            assert!(exceeds > 1000 && skipped > 1000, "{exceeds} {skipped}");
        }
        check::<Step<1>>();
        check::<Rk4Step<1>>();
    }

    #[test]
    fn root_of_a_cosine() {
        let t = locate_root(|t| t.cos(), 1.0, 2.0, 1f64.cos(), 2f64.cos(), 1e-14);
        assert!((t - std::f64::consts::FRAC_PI_2).abs() < 1e-13);
    }

    #[test]
    fn a_root_is_located_where_the_function_has_crossed_even_where_it_is_exactly_zero() {
        // Regula falsi's first point is the root itself, where g is exactly 0 (and -0).
        for (g, expected) in [
            (&(|t: f64| t - 0.5) as &dyn Fn(f64) -> f64, 1.0),
            (&|t: f64| 0.5 - t, -1.0),
        ] {
            let t = locate_root(g, 0.0, 1.0, g(0.0), g(1.0), 1e-14);
            assert!(t > 0.5 && t - 0.5 <= 1e-14, "{t}");
            assert_eq!(g(t).signum(), expected, "g({t}) = {}", g(t));
        }
    }
}
