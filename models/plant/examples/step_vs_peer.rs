//! The criterion bench's main ratio, interleaved: HeliPlant's default fmi2DoStep at h = 1 ms
//! in free flight against its peer, four bare right-hand sides (1.1)-(1.7) with libm's sin and
//! cos, in alternating blocks, so that a slow moment of a shared machine hits both alike.
//! Prints each one's best and median block and the ratio per round (min, median, max).
//!
//!     cargo run --release -p heli-plant --example step_vs_peer [ROUNDS]
use std::time::Instant;

#[path = "../benches/shared/mod.rs"]
mod shared;
use shared::{FreeFlight, Peer};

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
    let mut flight = FreeFlight::new(None);
    let mut step_block = || {
        let t0 = Instant::now();
        for _ in 0..BLOCK {
            flight.step();
        }
        t0.elapsed().as_nanos() as f64 / f64::from(BLOCK)
    };
    let peer = Peer::new();
    // As the criterion bench's peer: the count of stages not a constant there either.
    let stages = std::hint::black_box(4);
    let peer_block = || {
        let t0 = Instant::now();
        for _ in 0..BLOCK {
            std::hint::black_box(peer.run(stages));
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
