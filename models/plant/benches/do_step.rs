//! fmi2DoStep of HeliPlant at h = 1 ms through the C entry point, in free flight and resting
//! on a stop at the default tolerance (Runge-Kutta 4(3)) and in free flight at 1e-12
//! (Dormand-Prince 5(4)) and 1e-6, next to their peers measured in the same run: five and seven
//! evaluations of the bare right-hand side (1.1)-(1.7) with libm's sin and cos, the stages of
//! one step of each method done naively; and the set and get of one closed-loop step. The ratio is the cost of the FMI layer, error control and events, less what
//! the step saves (one libm sincos per step instead of one per stage).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fmi2_export::testing::Instance;
use heli_plant::physics::{equilibrium, rhs, Coefficients, Params, SinCos};
use heli_plant::HeliPlant;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("heli_plant");
    // Swinging freely near the equilibrium; started over every 0.2 s, before the unstable pitch
    // axis reaches a stop.
    for (name, tolerance) in [
        (
            "fmi2DoStep h=1ms, free flight (default 1e-10, Runge-Kutta 4(3))",
            None,
        ),
        (
            "fmi2DoStep h=1ms, free flight (tolerance 1e-12, Dormand-Prince 5(4))",
            Some(1e-12),
        ),
        ("fmi2DoStep h=1ms, free flight (tolerance 1e-6)", Some(1e-6)),
    ] {
        let i = Instance::<HeliPlant>::new("bench");
        let start = |i: &Instance<HeliPlant>| {
            assert_eq!(i.reset(), 0);
            assert_eq!(i.set_real(&[40], &[0.17]), 0); // phistart_H = 10 deg
            assert_eq!(i.setup(tolerance, 0.0, None), 0);
            assert_eq!(i.enter_init(), 0);
            assert_eq!(i.exit_init(), 0);
        };
        start(&i);
        let mut t = 0.0;
        g.bench_function(name, |b| {
            b.iter(|| {
                if t >= 0.2 {
                    start(&i);
                    t = 0.0;
                }
                assert_eq!(i.do_step(black_box(t), 1e-3), 0);
                t += 1e-3;
            })
        });
        // As in a closed loop: new voltages before every step (the set is measured below).
        start(&i);
        let mut t = 0.0;
        g.bench_function(format!("{name}, with fmi2SetReal of new voltages"), |b| {
            b.iter(|| {
                if t >= 0.2 {
                    start(&i);
                    t = 0.0;
                }
                let u = [7.033 + t, 4.343 - t];
                assert_eq!(i.set_real(&[50, 51], black_box(&u)), 0);
                assert_eq!(i.do_step(black_box(t), 1e-3), 0);
                t += 1e-3;
            })
        });
    }
    // The same step without the FMI layer: the model's own do_step, as the layer calls it.
    {
        use fmi2_export::{Model, StepContext};
        let start = || {
            let mut m = HeliPlant::default();
            m.phistart_H = 0.17;
            m.update().unwrap();
            m.start(0.0);
            m
        };
        let mut m = start();
        let mut t = 0.0;
        g.bench_function(
            "HeliPlant::do_step h=1ms, free flight (default), no FMI layer",
            |b| {
                b.iter(|| {
                    if t >= 0.2 {
                        m = start();
                        t = 0.0;
                    }
                    let mut ctx = StepContext {
                        tolerance: None,
                        events: &mut |_| {},
                    };
                    m.do_step(black_box(t), 1e-3, &mut ctx).unwrap();
                    t += 1e-3;
                })
            },
        );
    }
    // Resting on the lower stop of phi_H (the rotors off): the contact mode's event functions
    // need the torques.
    let rest = Instance::<HeliPlant>::new("rest");
    assert_eq!(
        rest.set_real(&[40, 50, 51], &[-1.0471975511965976, 0.0, 0.0]),
        0
    );
    rest.initialize();
    let mut t = 0.0;
    g.bench_function("fmi2DoStep h=1ms, on a stop (default)", |b| {
        b.iter(|| {
            assert_eq!(rest.do_step(black_box(t), 1e-3), 0);
            t += 1e-3;
        })
    });
    // The FMI layer's set and get of one closed-loop step: the voltages in, the sensor voltages
    // out.
    let io = Instance::<HeliPlant>::new("io");
    io.initialize();
    let mut u = 7.0;
    g.bench_function("fmi2SetReal U_R, U_S", |b| {
        b.iter(|| {
            u = if u > 8.0 { 7.0 } else { u + 1e-3 };
            assert_eq!(io.set_real(&[50, 51], &[black_box(u), 4.0]), 0);
        })
    });
    g.bench_function("fmi2GetReal y_H, y_V", |b| {
        let mut y = [0.0; 2];
        b.iter(|| {
            assert_eq!(io.get_real_into(black_box(&[66, 67]), &mut y), 0);
            y
        })
    });
    let p = Params::default();
    let co = Coefficients::new(&p);
    let eq = equilibrium(&p).unwrap();
    let x = [eq.omega_R, 0.17, 0.0, eq.omega_S, 0.0, 0.0];
    for stages in [4, 5, 7] {
        g.bench_function(format!("peer: {stages} x rhs"), |b| {
            b.iter(|| {
                let mut y = black_box(x);
                for _ in 0..stages {
                    let d = rhs(
                        &p,
                        &co,
                        &y,
                        black_box(eq.U_R),
                        black_box(eq.U_S),
                        SinCos::of(y[1]),
                    );
                    // Every component moves, as between stages: no sin or cos can be hoisted.
                    y = std::array::from_fn(|i| y[i] + 1e-9 * d[i]);
                }
                y
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
