//! The sweep's random numbers: independent of the order of the runs and the number of
//! workers.

use super::file::Kind;

/// SplitMix64: the sweep's random numbers. Written here (not a crate's generator) because the
/// numbers are part of a sweep file's meaning: the same file must give the same runs with any
/// version of anything.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in (0, 1) for draw `k` of variation `v` in run `run`: independent of the
/// order and the number of workers.
fn unit(seed: u64, run: usize, v: usize, k: u64) -> f64 {
    let bits = splitmix(splitmix(splitmix(seed ^ run as u64) ^ v as u64) ^ k);
    ((bits >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

pub(super) fn draw(kind: &Kind, seed: u64, run: usize, v: usize) -> f64 {
    match *kind {
        Kind::Listed(_) => unreachable!("listed values are not drawn"),
        Kind::Uniform(lo, hi) => lo + (hi - lo) * unit(seed, run, v, 0),
        Kind::LogUniform(lo, hi) => (lo.ln() + (hi.ln() - lo.ln()) * unit(seed, run, v, 0)).exp(),
        Kind::Normal {
            mean,
            sd,
            low,
            high,
        } => {
            // Box-Muller, drawn again (up to 1000 times) until inside [low, high].
            for k in 0..1000u64 {
                let (u1, u2) = (unit(seed, run, v, 2 * k), unit(seed, run, v, 2 * k + 1));
                let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                let x = mean + sd * z;
                if x >= low && x <= high {
                    return x;
                }
            }
            mean.clamp(low, high)
        }
    }
}
