//! Random FMI call sequences against HeliPlant (see fmi2_export::fuzz for the invariants).
//! HELI_FUZZ_CALLS sets the number of calls (scripts/fuzz.sh runs 10^6).

use heli_plant::HeliPlant;

#[test]
fn random_call_sequences_keep_every_promise() {
    let calls = std::env::var("HELI_FUZZ_CALLS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(300_000);
    let seeds = [1, 2, 3, 0x5eed];
    let mut total = fmi2_export::fuzz::Report::default();
    for seed in seeds {
        let r = fmi2_export::fuzz::fuzz::<HeliPlant>(seed, calls / seeds.len() as u64);
        total.calls += r.calls;
        total.instances += r.instances;
        for (t, n) in total.by_status.iter_mut().zip(r.by_status) {
            *t += n;
        }
    }
    eprintln!("HeliPlant: {total:?}");
    assert_eq!(
        total.by_status[4], 0,
        "no fmi2Fatal (a panic inside): {total:?}"
    );
    assert!(
        total.by_status[0] > total.calls / 10,
        "enough calls succeed: {total:?}"
    );
}
