//! Random FMI 2.0 and 3.0 call sequences against HeliSignal (see fmi_export::fuzz and fuzz3 for the
//! invariants). HELI_FUZZ_CALLS sets the number of calls (scripts/fuzz.sh runs 10^6).

use heli_signal::HeliSignal;

#[test]
fn random_call_sequences_keep_every_promise() {
    let total = fmi_export::fuzz::fuzz_seeds::<HeliSignal>(&[1, 2, 3, 0x5eed], 100_000);
    eprintln!("HeliSignal: {total:?}");
    assert_eq!(
        total.by_status[4], 0,
        "no fmi2Fatal (a panic inside): {total:?}"
    );
    assert!(
        total.by_status[0] > total.calls / 10,
        "enough calls succeed: {total:?}"
    );
}

#[test]
fn random_fmi3_call_sequences_keep_every_promise() {
    let total = fmi_export::fuzz3::fuzz3_seeds::<HeliSignal>(&[1, 2, 0x5eed], 50_000);
    eprintln!("HeliSignal (FMI 3.0): {total:?}");
    assert_eq!(
        total.by_status[4], 0,
        "no fmi3Fatal (a panic inside): {total:?}"
    );
    assert!(
        total.by_status[0] > total.calls / 10,
        "enough calls succeed: {total:?}"
    );
}
