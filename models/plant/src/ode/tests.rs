use super::control::{may_exceed, next_step_size};
use super::pair::Pair;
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
            let s = <DormandPrince54 as Pair<1>>::attempt(&mut f, t, &x, &k1, h, 1e-10, &[1e-10]);
            let mid = t + 0.37 * h;
            worst_dense =
                worst_dense.max((DormandPrince54::dense(&s).at(mid)[0] - exact(mid)).abs());
            t += h;
            x = s.x1;
            k1 = s.last;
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
            let s = <RungeKutta43 as Pair<1>>::attempt(&mut f, t, &x, &k1, h, 0.0, &[1.0]);
            let (x1, k5, error) = (s.x1, s.last, s.error_squared.sqrt());
            let d = RungeKutta43::dense(&s);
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
    fn check(order: i32) {
        let (mut exceeds, mut skipped) = (0, 0);
        for i in 0..400 {
            let error = 1e-6 * 1.05f64.powi(i); // 1e-6 .. 3e2
            for j in 0..120 {
                let h = 1e-3;
                let proposed = h * 1.015f64.powi(j); // h .. 6 h
                let next = next_step_size(order, h, error);
                if may_exceed(order, h, error * error, proposed) {
                    exceeds += usize::from(next > proposed);
                } else {
                    assert!(next <= proposed, "{error} {proposed}: {next}");
                    skipped += 1;
                }
            }
        }
        assert!(exceeds > 1000 && skipped > 1000, "{exceeds} {skipped}");
    }
    check(<DormandPrince54 as Pair<1>>::ORDER);
    check(<RungeKutta43 as Pair<1>>::ORDER);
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
