//! fmi2DoStep of HeliPlant at h = 1 ms through the C entry point, in free flight and resting
//! on a stop, next to its peer measured in the same run: seven evaluations of the bare
//! right-hand side (1.1)-(1.7) with libm's sin and cos, the work of one Dormand-Prince step done
//! naively. The ratio is the cost of the FMI layer, error control and events, less what the
//! step saves (one libm sincos per step instead of seven).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fmi2_export::testing::Instance;
use heli_plant::physics::{equilibrium, rhs, Coefficients, Params, SinCos};
use heli_plant::HeliPlant;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("heli_plant");
    // Swinging freely near the equilibrium, at the default tolerance 1e-10; started over every
    // 0.2 s, before the unstable pitch axis reaches a stop.
    let i = Instance::<HeliPlant>::new("bench");
    let start = |i: &Instance<HeliPlant>| {
        assert_eq!(i.reset(), 0);
        assert_eq!(i.set_real(&[40], &[0.17]), 0); // phistart_H = 10 deg
        i.initialize();
    };
    start(&i);
    let mut t = 0.0;
    g.bench_function("fmi2DoStep h=1ms, free flight", |b| {
        b.iter(|| {
            if t >= 0.2 {
                start(&i);
                t = 0.0;
            }
            assert_eq!(i.do_step(black_box(t), 1e-3), 0);
            t += 1e-3;
        })
    });
    // Resting on the lower stop of phi_H (the rotors off): the contact mode's event functions
    // need the torques.
    let rest = Instance::<HeliPlant>::new("rest");
    assert_eq!(
        rest.set_real(&[40, 50, 51], &[-1.0471975511965976, 0.0, 0.0]),
        0
    );
    rest.initialize();
    let mut t = 0.0;
    g.bench_function("fmi2DoStep h=1ms, on a stop", |b| {
        b.iter(|| {
            assert_eq!(rest.do_step(black_box(t), 1e-3), 0);
            t += 1e-3;
        })
    });
    let p = Params::default();
    let co = Coefficients::new(&p);
    let eq = equilibrium(&p).unwrap();
    let x = [eq.omega_R, 0.17, 0.0, eq.omega_S, 0.0, 0.0];
    g.bench_function("peer: 7 x rhs", |b| {
        b.iter(|| {
            let mut y = black_box(x);
            for _ in 0..7 {
                let d = rhs(
                    &p,
                    &co,
                    &y,
                    black_box(eq.U_R),
                    black_box(eq.U_S),
                    SinCos::of(y[1]),
                );
                y[2] += 1e-9 * d[2];
            }
            y
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
