//! Two embedded Runge-Kutta methods, each a [`pair::Pair`]: Dormand and Prince's, order 5(4)
//! ([`dormand_prince`]), and the classical fourth-order method with a third-order solution
//! embedded through its last stage, order 4(3) ([`runge_kutta`]); the step size rule
//! ([`control`]), event location ([`events`]), and [`integrate`], the loop of step control,
//! rejection and event location over a [`Hybrid`] system (`integrate.rs`), which knows
//! nothing of the model beyond that trait.
//!
//! Written here rather than taken from a crate because the plant needs, all at once: state
//! events located on the dense output with a change of the right-hand side after each, fixed-
//! size arrays with no allocation per step, and a step that can be rolled back whole.
//! The Rust ODE crates offer some of these, none all.

pub mod control;
pub mod dormand_prince;
pub mod events;
mod integrate;
pub mod pair;
pub mod runge_kutta;
#[cfg(test)]
mod tests;

pub use dormand_prince::DormandPrince54;
pub use events::locate_root;
use integrate::integrate_with;
pub use runge_kutta::RungeKutta43;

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
            integrate_with::<DormandPrince54, S, N, E>(system, t0, t_end, start, control)
        }
        Method::RungeKutta43 => {
            integrate_with::<RungeKutta43, S, N, E>(system, t0, t_end, start, control)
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
