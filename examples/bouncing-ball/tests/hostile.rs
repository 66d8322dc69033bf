//! The hostile host of fmi-test-kit against the continuous-model path, both versions: call
//! sequences and FMU states decoded from pseudo-random bytes (a fixed seed, so a failure
//! repeats), with the session's own checks after every call; no panic may escape and nothing
//! may hang (each doStep's work is bounded by the layer).

use fmi_test_kit::{fmu2, fmu3, run_api_sequence, run_fmu_state};

/// `n` byte strings of up to 512 bytes from xorshift64* with a fixed seed.
fn inputs(n: usize) -> Vec<Vec<u8>> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        s.wrapping_mul(0x2545_F491_4F6C_DD1D)
    };
    (0..n)
        .map(|_| {
            let len = (next() % 512) as usize;
            (0..len).map(|_| next() as u8).collect()
        })
        .collect()
}

#[test]
fn hostile_call_sequences_are_survived_in_both_versions() {
    let (fmu2, fmu3) = (fmu2!(example_bouncing_ball), fmu3!(example_bouncing_ball));
    for data in inputs(300) {
        run_api_sequence(&fmu2, &data);
        run_api_sequence(&fmu3, &data);
    }
}

#[test]
fn hostile_fmu_states_are_refused_or_restored_in_both_versions() {
    let (fmu2, fmu3) = (fmu2!(example_bouncing_ball), fmu3!(example_bouncing_ball));
    for data in inputs(300) {
        run_fmu_state(&fmu2, &data);
        run_fmu_state(&fmu3, &data);
    }
}
