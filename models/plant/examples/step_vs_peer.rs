//! The criterion bench's main ratio, interleaved: HeliPlant's default fmi2DoStep at h = 1 ms
//! in free flight against its peer, four bare right-hand sides (1.1)-(1.7) with libm's sin and
//! cos, in alternating blocks, so that a slow moment of a shared machine hits both alike.
//! Prints each one's best and median block and the ratio per round (min, median, max).
//!
//!     cargo run --release -p heli-plant --example step_vs_peer [ROUNDS]
use fmi2_export::testing::Instance;
use heli_plant::physics::{equilibrium, rhs, Coefficients, Params, SinCos};
use heli_plant::HeliPlant;
use std::hint::black_box;
use std::time::Instant;

/// Calls per block: long enough to dwarf the clock's resolution, short enough to interleave
/// often.
const BLOCK: u32 = 20_000;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map_or(40, |a| a.parse().expect("ROUNDS: a number"));
    let i = Instance::<HeliPlant>::new("bench");
    let start = |i: &Instance<HeliPlant>| {
        assert_eq!(i.reset(), 0);
        assert_eq!(i.set_real(&[40], &[0.17]), 0); // phistart_H = 10 deg
        assert_eq!(i.setup(None, 0.0, None), 0);
        assert_eq!(i.enter_init(), 0);
        assert_eq!(i.exit_init(), 0);
    };
    start(&i);
    let mut t = 0.0;
    // As in the criterion bench: swinging freely, started over every 0.2 s, before the
    // unstable pitch axis reaches a stop.
    let mut step_block = || {
        let t0 = Instant::now();
        for _ in 0..BLOCK {
            if t >= 0.2 {
                start(&i);
                t = 0.0;
            }
            assert_eq!(i.do_step(black_box(t), 1e-3), 0);
            t += 1e-3;
        }
        t0.elapsed().as_nanos() as f64 / f64::from(BLOCK)
    };
    let p = Params::default();
    let co = Coefficients::new(&p);
    let eq = equilibrium(&p).unwrap();
    let x = [eq.omega_R, 0.17, 0.0, eq.omega_S, 0.0, 0.0];
    let peer_block = || {
        let t0 = Instant::now();
        for _ in 0..BLOCK {
            // As the criterion bench's peer: the count of stages not a constant there either.
            let mut y = black_box(x);
            for _ in 0..black_box(4) {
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
            black_box(y);
        }
        t0.elapsed().as_nanos() as f64 / f64::from(BLOCK)
    };
    let (mut steps, mut peers, mut ratios) = (vec![], vec![], vec![]);
    for round in 0..rounds {
        let (s, q) = if round % 2 == 0 {
            let s = step_block();
            (s, peer_block())
        } else {
            let q = peer_block();
            (step_block(), q)
        };
        steps.push(s);
        peers.push(q);
        ratios.push(s / q);
    }
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "fmi2DoStep h=1ms, free flight, default: best {:.1} ns, median {:.1} ns",
        best(&steps),
        median(&mut steps.clone())
    );
    println!(
        "peer, 4 bare right-hand sides:          best {:.1} ns, median {:.1} ns",
        best(&peers),
        median(&mut peers.clone())
    );
    println!(
        "ratio per round ({rounds} rounds): min {:.3}, median {:.3}, max {:.3}; best against best {:.3}",
        best(&ratios),
        median(&mut ratios.clone()),
        ratios.iter().copied().fold(0.0, f64::max),
        best(&steps) / best(&peers)
    );
}
