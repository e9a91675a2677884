//! Event location: where an event function changes sign inside a step.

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
