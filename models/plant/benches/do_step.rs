//! fmi2DoStep of HeliPlant at h = 1 ms through the C entry point, in free flight and resting
//! on a stop at the default tolerance (Runge-Kutta 4(3)) and in free flight at 1e-12
//! (Dormand-Prince 5(4)) and 1e-6, each free-flight step right before its peer: four (4(3)) and
//! seven (5(4)) evaluations of the bare right-hand side (1.1)-(1.7) with libm's sin and cos, the
//! stages of one step done naively, measured next to the step because the machine's speed
//! drifts over the minutes the whole run takes; and the set and get of one closed-loop step.
//! The ratio is the cost of the FMI layer, error control and events, less what the step saves
//! (libm's sincos in no stage, instead of in every one).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fmi_export::testing::Instance;
use heli_plant::HeliPlant;

mod shared;
use shared::{FreeFlight, Peer};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("heli_plant");
    let peer = Peer::new();
    for (name, tolerance, stages) in [
        (
            "fmi2DoStep h=1ms, free flight (default 1e-10, Runge-Kutta 4(3))",
            None,
            Some(4),
        ),
        (
            "fmi2DoStep h=1ms, free flight (tolerance 1e-12, Dormand-Prince 5(4))",
            Some(1e-12),
            Some(7),
        ),
        (
            "fmi2DoStep h=1ms, free flight (tolerance 1e-6)",
            Some(1e-6),
            None,
        ),
    ] {
        let mut flight = FreeFlight::new(tolerance);
        g.bench_function(name, |b| b.iter(|| flight.step()));
        if let Some(stages) = stages {
            g.bench_function(format!("peer: {stages} x rhs"), |b| {
                b.iter(|| peer.run(stages))
            });
        }
        // As in a closed loop: new voltages before every step (the set is measured below).
        let mut flight = FreeFlight::new(tolerance);
        g.bench_function(format!("{name}, with fmi2SetReal of new voltages"), |b| {
            b.iter(|| {
                flight.step_after(|i, t| {
                    let u = [7.033 + t, 4.343 - t];
                    assert_eq!(i.set_real(&[50, 51], black_box(&u)), 0);
                })
            })
        });
    }
    // The same step without the FMI layer: the model's own do_step, as the layer calls it.
    {
        use fmi_export::{Model, StepContext};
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
    // Four right-hand sides and the carried stage's: a doStep that evaluates its first stage.
    g.bench_function("peer: 5 x rhs", |b| b.iter(|| peer.run(5)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
