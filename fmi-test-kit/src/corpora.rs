//! The fuzz targets of one FMU as ordinary tests, both versions ([`fuzz_replay_tests!`]): every
//! committed corpus file and every crash or hang input found (`fuzz/corpus/<target>/`,
//! `fuzz/artifacts/<target>/`) runs through the same functions as under cargo-fuzz, each within
//! a deadline, plus the checks that the harness reads the FMU as the fuzzer does.

use std::path::Path;
use std::time::Duration;

use crate::seeds::{api_sequence_seeds, fmu_state_seeds};
use crate::{replay, run_api_sequence, run_fmu_state, state, Fmi, Fmi2, Fmi3, Fmu};

/// How long one input may run before it counts as a hang.
const DEADLINE: Duration = Duration::from_secs(30);

/// What a fuzz target decodes its bytes into.
#[derive(Debug, Clone, Copy)]
pub enum Decoder {
    /// An FMI call sequence ([`run_api_sequence`]).
    ApiSequence,
    /// A serialized FMU state ([`run_fmu_state`]).
    FmuState,
}

/// Replays `target` under `repo_root` through `decoder` on `fmu`, and checks that the
/// target's seeds are among its files.
pub fn replay_target<V: Fmi>(
    fmu: &'static Fmu<V>,
    repo_root: &Path,
    target: &str,
    decoder: Decoder,
) {
    let (seeds, run): (usize, fn(&Fmu<V>, &[u8])) = match decoder {
        Decoder::ApiSequence => (api_sequence_seeds(fmu).len(), run_api_sequence),
        Decoder::FmuState => (fmu_state_seeds(fmu).len(), run_fmu_state),
    };
    let files = replay(repo_root, target, DEADLINE, move |d| run(fmu, d));
    assert!(
        files >= seeds,
        "{target}: only {files} corpus files, the {seeds} seeds are missing"
    );
}

/// The harness reads both descriptions of `model` alike.
pub fn check_descriptions(fmu2: &Fmu<Fmi2>, fmu3: &Fmu<Fmi3>, model: &str) {
    assert_eq!(fmu2.name, model);
    assert_eq!(fmu3.name, model);
    assert!(fmu2.token.starts_with('{'), "{}", fmu2.token);
    assert!(fmu3.token.starts_with('{'), "{}", fmu3.token);
    assert!(!fmu2.real_outputs().is_empty());
    assert_eq!(fmu2.real_outputs(), fmu3.real_outputs());
    assert!(fmu3.reference("time").is_some());
    assert!(fmu2.categories.contains(&"logStatusError".to_string()));
    assert_eq!(fmu2.categories, fmu3.categories);
}

/// Re-signed real states reach the decoder in both versions: a template re-signed unchanged
/// is accepted ([`run_fmu_state`] asserts it); one with a byte of its payload changed gets past
/// the checksum to the payload's own checks.
pub fn check_resigned_states(fmu2: &Fmu<Fmi2>, fmu3: &Fmu<Fmi3>) {
    fn unchanged<V: Fmi>(fmu: &Fmu<V>) {
        for t in 0..fmu.templates().len() as u8 {
            run_fmu_state(fmu, &[2, t]);
            run_fmu_state(fmu, &[3, t]);
        }
    }
    unchanged(fmu2);
    unchanged(fmu3);
    for template in fmu2.templates() {
        let (header, payload) = state::split(template).unwrap();
        let mut edited = payload.to_vec();
        edited[0] = b'[';
        let mut unsigned = template.clone();
        unsigned[header.len() + 8] = b'[';
        let forged = state::sign(header, &edited);
        let (status, forged_log) = state::offer_state(fmu2, &forged);
        assert_ne!(status, crate::OK);
        let (status, unsigned_log) = state::offer_state(fmu2, &unsigned);
        assert_ne!(status, crate::OK);
        assert_ne!(
            forged_log, unsigned_log,
            "the re-signed payload met the checksum's refusal"
        );
    }
}

/// The fuzz-replay tests of the FMU crate `$fmu` (model `$model`), whose targets are
/// `api_sequence_$short`, `fmu_state_$short` (FMI 2.0), `api_sequence3_$short` and
/// `fmu_state3_$short` (FMI 3.0): one test per target, the harness's view of both
/// descriptions, re-signed states, and the ignored `write_seed_corpus`, which regenerates the
/// seed files of all four (`cargo test --release -p <crate> --test fmu fuzz_replay --
/// --ignored`). Use in a test module of the FMU crate.
#[macro_export]
macro_rules! fuzz_replay_tests {
    // One test per target: (test: FMU, target's prefix, decoder).
    (@replay $short:literal; $($test:ident: $fmu:ident, $prefix:literal, $decoder:ident;)*) => {
        $(
            #[test]
            fn $test() {
                let target = concat!($prefix, $short);
                let decoder = $crate::corpora::Decoder::$decoder;
                $crate::corpora::replay_target($fmu(), &repo_root(), target, decoder);
            }
        )*
    };
    // The FMU of one version, built on first use (`$get` is also the name of its macro).
    (@fmu $get:ident: $version:ident = $fmu:ident) => {
        fn $get() -> &'static $crate::Fmu<$crate::$version> {
            static FMU: ::std::sync::OnceLock<$crate::Fmu<$crate::$version>> =
                ::std::sync::OnceLock::new();
            FMU.get_or_init(|| $crate::$get!($fmu))
        }
    };
    ($fmu:ident, $short:literal, $model:literal) => {
        $crate::fuzz_replay_tests!(@fmu fmu2: Fmi2 = $fmu);
        $crate::fuzz_replay_tests!(@fmu fmu3: Fmi3 = $fmu);

        fn repo_root() -> ::std::path::PathBuf {
            ::std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
        }

        $crate::fuzz_replay_tests!(@replay $short;
            fmi2_api_sequence_corpus_replays_cleanly: fmu2, "api_sequence_", ApiSequence;
            fmi2_fmu_state_corpus_replays_cleanly: fmu2, "fmu_state_", FmuState;
            fmi3_api_sequence_corpus_replays_cleanly: fmu3, "api_sequence3_", ApiSequence;
            fmi3_fmu_state_corpus_replays_cleanly: fmu3, "fmu_state3_", FmuState;
        );

        #[test]
        fn the_harness_sees_the_description_of_both_versions() {
            $crate::corpora::check_descriptions(fmu2(), fmu3(), $model);
        }

        #[test]
        fn re_signed_real_states_reach_the_decoder_in_both_versions() {
            $crate::corpora::check_resigned_states(fmu2(), fmu3());
        }

        #[test]
        #[ignore]
        fn write_seed_corpus() {
            let (root, target) = (repo_root(), |prefix: &str| format!("{prefix}{}", $short));
            let (api2, state2) = (target("api_sequence_"), target("fmu_state_"));
            $crate::write_seed_corpus(&root, fmu2(), &api2, &state2).unwrap();
            let (api3, state3) = (target("api_sequence3_"), target("fmu_state3_"));
            $crate::write_seed_corpus(&root, fmu3(), &api3, &state3).unwrap();
        }
    };
}
