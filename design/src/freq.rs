//! Frequency-domain analysis of a loop L(s): Bode data, gain and phase margins, the delay
//! margin, the Nyquist stability count, closed-loop poles and the stable range of gains.

use crate::tf::{Poly, Zpk};
use nalgebra::{Complex, DMatrix};
use serde::Serialize;
use std::f64::consts::PI;

/// `n` frequencies from `lo` to `hi`, evenly spaced on a log scale.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64))
        .collect()
}

/// The margins of a loop, as Matlab's `margin` reports them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// Gain crossover frequency |L(jw)| = 1 \[rad/s\] (the one with the smallest phase margin).
    pub crossover: Option<f64>,
    /// 180 deg + arg L(j crossover) \[deg\].
    pub phase_margin: Option<f64>,
    /// Phase crossover frequency arg L(jw) = -180 deg \[rad/s\] (the one with the smallest |gain margin|).
    pub phase_crossover: Option<f64>,
    /// -20 log10 |L(j phase_crossover)| \[dB\].
    pub gain_margin_db: Option<f64>,
    /// How much pure delay the loop tolerates: phase margin / crossover \[s\].
    pub delay_margin: Option<f64>,
}

fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let flo = f(lo);
    for _ in 0..100 {
        let mid = (lo * hi).sqrt();
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

/// Phase margin in degrees, wrapped into (-180, 180].
fn wrap_deg(x: f64) -> f64 {
    let y = (x + 180.0).rem_euclid(360.0) - 180.0;
    if y == -180.0 {
        180.0
    } else {
        y
    }
}

/// Margins of `l` on 1e-3 .. 1e3 rad/s, scanned at 1000 points per decade.
pub fn margins(l: &Zpk) -> Margins {
    margins_scanned(l, 6000)
}

/// Margins of `l`, scanned at `n` points on 1e-3 .. 1e3 rad/s; each crossing is then refined
/// by bisection, so the scan density only decides which crossings are seen.
pub fn margins_scanned(l: &Zpk, n: usize) -> Margins {
    let grid = log_grid(1e-3, 1e3, n);
    let lm = |w: f64| l.magnitude(w).ln();
    let mut best_pm: Option<(f64, f64)> = None;
    for pair in grid.windows(2) {
        let (a, b) = (lm(pair[0]), lm(pair[1]));
        if (a > 0.0) != (b > 0.0) {
            let wc = bisect(lm, pair[0], pair[1]);
            let pm = wrap_deg(180.0 + l.phase(wc).to_degrees());
            if best_pm.is_none_or(|(_, p)| pm < p) {
                best_pm = Some((wc, pm));
            }
        }
    }
    // Phase crossovers: arg L = -180 deg + k 360 deg.
    let ph = |w: f64| l.phase(w).to_degrees();
    let mut best_gm: Option<(f64, f64)> = None;
    for pair in grid.windows(2) {
        let (a, b) = (ph(pair[0]), ph(pair[1]));
        let k = ((a.min(b) + 180.0) / 360.0).ceil();
        let level = -180.0 + 360.0 * k;
        if (a - level) * (b - level) <= 0.0 && a != b {
            let w = bisect(|w| ph(w) - level, pair[0], pair[1]);
            let gm = -20.0 * l.magnitude(w).log10();
            if best_gm.is_none_or(|(_, g)| gm.abs() < g.abs()) {
                best_gm = Some((w, gm));
            }
        }
    }
    Margins {
        crossover: best_pm.map(|p| p.0),
        phase_margin: best_pm.map(|p| p.1),
        phase_crossover: best_gm.map(|g| g.0),
        gain_margin_db: best_gm.map(|g| g.1),
        delay_margin: best_pm
            .filter(|p| p.1 > 0.0)
            .map(|(wc, pm)| pm.to_radians() / wc),
    }
}

/// The poles of the unity negative feedback loop around `l`: roots of den + num.
pub fn closed_loop_poles(l: &Zpk) -> Vec<Complex<f64>> {
    let (num, den) = l.to_tf();
    den.add(&num).roots()
}

/// Whether every value has a negative real part.
pub fn all_stable(poles: &[Complex<f64>]) -> bool {
    poles.iter().all(|p| p.re < 0.0)
}

/// The Nyquist count for unity negative feedback around L.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Nyquist {
    /// Open-loop poles in the open right half plane (P).
    pub open_loop_unstable_poles: usize,
    /// Counterclockwise encirclements of -1 by L along the Nyquist contour (N).
    pub encirclements_ccw: i64,
    /// Closed-loop poles in the right half plane, Z = P - N.
    pub closed_loop_unstable_poles: i64,
    pub stable: bool,
}

/// The argument change of 1 + L along s(t), t in [t0, t1], refined until each piece turns by
/// less than 0.2 rad.
fn arg_change(l: &Zpk, s: &dyn Fn(f64) -> Complex<f64>, t0: f64, t1: f64, n: usize) -> f64 {
    fn piece(
        l: &Zpk,
        s: &dyn Fn(f64) -> Complex<f64>,
        a: f64,
        b: f64,
        fa: Complex<f64>,
        fb: Complex<f64>,
        depth: u32,
    ) -> f64 {
        let d = (fb / fa).arg();
        if d.abs() < 0.2 || depth > 50 {
            return d;
        }
        let m = 0.5 * (a + b);
        let fm = l.eval(s(m)) + 1.0;
        piece(l, s, a, m, fa, fm, depth + 1) + piece(l, s, m, b, fm, fb, depth + 1)
    }
    let mut total = 0.0;
    let mut prev_t = t0;
    let mut prev_f = l.eval(s(t0)) + 1.0;
    for i in 1..=n {
        let t = t0 + (t1 - t0) * i as f64 / n as f64;
        let f = l.eval(s(t)) + 1.0;
        total += piece(l, s, prev_t, t, prev_f, f, 0);
        prev_t = t;
        prev_f = f;
    }
    total
}

/// Counts the encirclements of -1 by L(s) along the Nyquist contour: up the imaginary axis
/// from -jR to jR, around poles on the axis by small semicircles to the right, and back by the
/// large semicircle through the right half plane. Z = P - N gives the unstable closed-loop poles.
pub fn nyquist(l: &Zpk) -> Nyquist {
    let r = 1e5;
    let eps = 1e-6;
    let mut axis_poles: Vec<f64> = l
        .poles
        .iter()
        .filter(|p| p.re.abs() < 1e-9)
        .map(|p| p.im)
        .collect();
    axis_poles.sort_by(f64::total_cmp);
    axis_poles.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    // w(u) = sinh(u) spreads samples evenly on a log scale in both directions.
    let u_of = |w: f64| w.asinh();
    let mut total = 0.0;
    let mut start = -r;
    let line = |lo: f64, hi: f64| {
        let f = move |u: f64| Complex::new(0.0, u.sinh());
        arg_change(l, &f, u_of(lo), u_of(hi), 1000)
    };
    for &w0 in &axis_poles {
        let e = eps * w0.abs().max(1.0);
        total += line(start, w0 - e);
        let arc = move |th: f64| Complex::new(0.0, w0) + Complex::from_polar(e, th);
        total += arg_change(l, &arc, -PI / 2.0, PI / 2.0, 400);
        start = w0 + e;
    }
    total += line(start, r);
    let big = move |th: f64| Complex::from_polar(r, th);
    total += arg_change(l, &big, PI / 2.0, -PI / 2.0, 400);
    let n_ccw = (total / (2.0 * PI)).round() as i64;
    let p = l.poles.iter().filter(|p| p.re > 1e-9).count();
    let z = p as i64 - n_ccw;
    Nyquist {
        open_loop_unstable_poles: p,
        encirclements_ccw: n_ccw,
        closed_loop_unstable_poles: z,
        stable: z == 0,
    }
}

/// The interval of gain factors g around g = 1 for which the loop g*L is stable, scanned on
/// 1e-3 .. 1e3 and refined by bisection; `None` if g = 1 is unstable. An end at the scan's
/// limit means the loop stays stable beyond it.
pub fn stable_gain_range(l: &Zpk) -> Option<(f64, f64)> {
    let stable = |g: f64| all_stable(&closed_loop_poles(&l.scaled(g)));
    if !stable(1.0) {
        return None;
    }
    let grid = log_grid(1e-3, 1e3, 601);
    let one = grid.iter().position(|&g| g >= 1.0).unwrap_or(300);
    let refine = |a: f64, b: f64| {
        // a stable, b unstable
        let (mut a, mut b) = (a, b);
        for _ in 0..60 {
            let m = (a * b).sqrt();
            if stable(m) {
                a = m;
            } else {
                b = m;
            }
        }
        a
    };
    let mut hi = grid[grid.len() - 1];
    let mut prev = 1.0;
    for &g in &grid[one..] {
        if !stable(g) {
            hi = refine(prev, g);
            break;
        }
        prev = g;
    }
    let mut lo = grid[0];
    let mut prev = 1.0;
    for &g in grid[..one].iter().rev() {
        if !stable(g) {
            lo = refine(prev, g);
            break;
        }
        prev = g;
    }
    Some((lo, hi))
}

/// One point of a Bode diagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodePoint {
    pub w: f64,
    pub magnitude_db: f64,
    pub phase_deg: f64,
}

/// The Bode diagram of `g` on `grid`.
pub fn bode(g: &Zpk, grid: &[f64]) -> Vec<BodePoint> {
    grid.iter()
        .map(|&w| BodePoint {
            w,
            magnitude_db: 20.0 * g.magnitude(w).log10(),
            phase_deg: g.phase(w).to_degrees(),
        })
        .collect()
}

/// Eigenvalues of a real square matrix.
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    a.complex_eigenvalues().iter().copied().collect()
}

/// Step-response figures of a stable SISO system.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepFigures {
    pub final_value: f64,
    /// 10 % to 90 % of the final value \[s\].
    pub rise_time: Option<f64>,
    /// (peak - final)/|final| [%].
    pub overshoot_percent: f64,
    /// Last time outside the 2 % band \[s\].
    pub settling_time: Option<f64>,
}

/// The step response of num/den at `dt` until `t_end`, exactly for the held unit step
/// (controllable canonical form, zero-order-hold by the matrix exponential).
pub fn step_response(num: &Poly, den: &Poly, dt: f64, t_end: f64) -> Vec<(f64, f64)> {
    let den = den.trimmed();
    let a0 = den.0[0];
    let n = den.0.len() - 1;
    let mut b = vec![0.0; n + 1];
    let num = num.trimmed();
    for (i, c) in num.0.iter().enumerate() {
        b[n + 1 - num.0.len() + i] = c / a0;
    }
    let a: Vec<f64> = den.0.iter().map(|c| c / a0).collect();
    let d = b[0];
    // x' = A x + B u with A the companion matrix, y = C x + D u.
    let mut m = DMatrix::<f64>::zeros(n + 1, n + 1);
    for j in 0..n {
        m[(0, j)] = -a[j + 1] * dt;
    }
    for i in 1..n {
        m[(i, i - 1)] = dt;
    }
    m[(0, n)] = dt;
    let e = m.exp();
    let phi = e.view((0, 0), (n, n)).into_owned();
    let gamma = e.view((0, n), (n, 1)).into_owned();
    let c: Vec<f64> = (1..=n).map(|i| b[i] - d * a[i]).collect();
    let mut x = nalgebra::DVector::<f64>::zeros(n);
    let steps = (t_end / dt).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let y = (0..n).map(|i| c[i] * x[i]).sum::<f64>() + d;
        out.push((k as f64 * dt, y));
        x = &phi * &x + &gamma;
    }
    out
}

/// Rise time, overshoot and settling time of a step response.
pub fn step_figures(response: &[(f64, f64)], final_value: f64) -> StepFigures {
    let f = final_value;
    let cross = |level: f64| {
        response
            .iter()
            .find(|(_, y)| (y - level * f) * f.signum() >= 0.0)
            .map(|(t, _)| *t)
    };
    let rise_time = match (cross(0.1), cross(0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let peak = response
        .iter()
        .map(|(_, y)| y * f.signum())
        .fold(f64::MIN, f64::max)
        * f.signum();
    let overshoot_percent = ((peak - f) / f.abs() * 100.0).max(0.0);
    let outside = response
        .iter()
        .rposition(|(_, y)| (y - f).abs() > 0.02 * f.abs());
    let settling_time = match outside {
        None => Some(0.0),
        Some(i) if i + 1 < response.len() => Some(response[i + 1].0),
        Some(_) => None,
    };
    StepFigures {
        final_value,
        rise_time,
        overshoot_percent,
        settling_time,
    }
}
