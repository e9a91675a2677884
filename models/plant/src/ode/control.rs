//! Step size control: the next step size from a step's error, for an error estimate of
//! order q.

/// The step size after a step with weighted error `error`, for an error estimate of order
/// `order` (its h^q): the usual controller 0.9 error^(-1/q) with growth at most 5 and
/// shrinkage at most 0.2 per step.
#[inline(always)]
pub fn next_step_size(order: i32, h: f64, error: f64) -> f64 {
    // 0.9 error^(-1/q) >= 5 for error <= (0.9/5)^q: the common case of a small step needs no
    // root (the bounds as decimals, exact for q = 4 and 5).
    let growth_limit = match order {
        4 => 0.001_049_76,
        5 => 0.000_188_956_8,
        q => 0.18f64.powi(q),
    };
    let factor = if error <= growth_limit {
        5.0
    } else if order == 4 {
        0.9 / error.sqrt().sqrt()
    } else {
        0.9 * error.powf(-1.0 / order as f64)
    };
    h * factor.clamp(0.2, 5.0)
}

/// Whether `next_step_size(order, h, error)` may exceed `proposed`, for `proposed >= h` (step
/// sizes below 1e15 s), from the square of `error`: false only where it certainly does not.
/// Multiplications only, so that the usual last step of a doStep, whose proposal rarely
/// grows, skips the controller's roots and division.
#[inline(always)]
pub fn may_exceed(order: i32, h: f64, error_squared: f64, proposed: f64) -> bool {
    // 0.9 error^(-1/q) h > proposed, squared (0.81^q error^-2 > (proposed/h)^2q).
    let (p, hh) = ((proposed * proposed).powi(order), (h * h).powi(order));
    proposed < 5.0 * h && error_squared * p < 0.81f64.powi(order) * hh * MARGIN
}

/// Slack of [`may_exceed`]'s comparisons for their rounding.
const MARGIN: f64 = 1.0 + 1e-9;
