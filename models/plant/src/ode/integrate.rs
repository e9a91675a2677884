//! The loop of step control, rejection and event location over a [`Hybrid`] system, for
//! either [`Pair`].

use super::control::{may_exceed, next_step_size};
use super::events::locate_root;
use super::pair::Pair;
use super::{Continuous, Control, Failure, Hybrid, Integrated, Rhs, Start};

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

#[inline(always)]
pub(super) fn integrate_with<P: Pair<N>, S: Hybrid<N, E>, const N: usize, const E: usize>(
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
        let s = P::attempt(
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
        let error_squared = s.error_squared;
        let accepted = error_squared <= 1.0;
        if !accepted {
            let error = error_squared.sqrt();
            h_proposed = if error.is_finite() {
                next_step_size(P::ORDER, h, error)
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
            next_step_size(P::ORDER, h, error_squared.sqrt())
        } else if may_exceed(P::ORDER, h, error_squared, h_proposed) {
            h_proposed.max(next_step_size(P::ORDER, h, error_squared.sqrt()))
        } else {
            h_proposed
        };
        let t1 = if last { t_end } else { t + h };
        // The earliest sign change of an event function inside the step, if any.
        let g0 = system.events(&x);
        let g1 = system.events(&s.x1);
        let crosses = |i: usize| (g0[i] < 0.0 && g1[i] >= 0.0) || (g0[i] > 0.0 && g1[i] <= 0.0);
        if !(0..E).any(crosses) {
            x = system.after_step(s.x1);
            t = t1;
            k1 = s.last;
            local = system.local_after(&local, &x);
            continue;
        }
        let dense = P::dense(&s);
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
            x = s.x1;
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
