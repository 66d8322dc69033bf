//! Seed inputs of the fuzz targets: ordinary sessions a fuzzer starts from, encoded for the
//! version's decoder, and real serialized states of the FMU (raw, as a payload, re-signed).

use std::path::Path;

use crate::session::op::*;
use crate::session::serialized_state_after;
use crate::state::{self, mode};
use crate::{Fmi, Fmu, Kind};

// Indices into the reader's table of interesting reals.
const H_TS: u8 = 4;
const H_25: u8 = 5;
const H_15: u8 = 6;
const H_37: u8 = 7;
const V_1000: u8 = 12;
/// Index of 1 in the reader's table of integers.
const I_ONE: u8 = 1;

// The encoders of calls for `V`'s decoder.

/// A get/set of `n` value references: FMI 3.0 reads an `nValues` byte (0: as many).
fn values<V: Fmi>(code: u8, n: u8, rest: &[u8]) -> Vec<u8> {
    let n_values: &[u8] = if V::N_VALUES { &[0] } else { &[] };
    [&[code, n][..], n_values, rest].concat()
}

/// Instantiate, `settings` (encoded calls), initialize, reference/iq_ref := 1000.
fn begin<V: Fmi>(settings: &[u8]) -> Vec<u8> {
    let setup = [SETUP_EXPERIMENT, 0, 0, 0, 0, ENTER_INITIALIZATION];
    let set = values::<V>(SET_REAL, 1, &[0, V_1000]);
    [
        &[INSTANTIATE, 0][..],
        settings,
        &setup,
        &set,
        &[EXIT_INITIALIZATION],
    ]
    .concat()
}

/// A step of table value `h` from the current time, then a get of value reference 2.
fn steps<V: Fmi>(hs: &[u8]) -> Vec<u8> {
    hs.iter()
        .flat_map(|&h| [vec![DO_STEP, 0, h], values::<V>(GET_REAL, 1, &[2])].concat())
        .collect()
}

const END: [u8; 2] = [TERMINATE, FREE_INSTANCE];

/// Sets every Boolean parameter of `fmu` to true (e.g. the drive's limits).
fn booleans_on<V: Fmi>(fmu: &Fmu<V>) -> Vec<u8> {
    fmu.references(Kind::Boolean, "parameter")
        .iter()
        .filter(|&&vr| vr < 48)
        .flat_map(|&vr| values::<V>(SET_BOOLEAN, 1, &[vr as u8, I_ONE]))
        .collect()
}

/// Seed inputs of [`crate::run_api_sequence`] for `fmu`: a normal run, irregular steps, FMU
/// states round trip, the optional functions, a second instance and a reset; the Boolean
/// parameters switched on, if there are any; FMI 3.0's own functions and NULL step outputs.
/// Each entry is (file name, bytes).
pub fn api_sequence_seeds<V: Fmi>(fmu: &Fmu<V>) -> Vec<(&'static str, Vec<u8>)> {
    let start = begin::<V>(&[]);
    let join = |parts: &[&[u8]]| parts.concat();
    // The start, `calls` and the end.
    let run = |calls: &[&[u8]]| join(&[&start, &calls.concat(), &END]);
    let ts = steps::<V>(&[H_TS]);
    // FMI 2.0: each optional function (which, value reference, order, value) and four status
    // getters (which, kind); FMI 3.0 reads the same bytes as its own.
    let optional: Vec<u8> = [[0, 0, 1, 2], [1, 2, 1, 2], [2, 2, 1, 2], [3, 0, 0, 0]]
        .iter()
        .flat_map(|args| [&[OPTIONAL_FUNCTIONS][..], args].concat())
        .collect();
    let extra: Vec<u8> = [[0, 0], [1, 2], [3, 3], [4, 1]]
        .iter()
        .flat_map(|args| [VERSION_EXTRA, args[0], args[1]])
        .collect();
    let mut seeds = vec![
        ("normal_run", run(&[&steps::<V>(&[H_TS; 4])])),
        (
            "irregular_steps",
            run(&[&steps::<V>(&[H_25, H_15, H_37, H_TS, H_37, H_25])]),
        ),
        (
            "state_round_trip",
            run(&[
                &steps::<V>(&[H_TS, H_TS]),
                &[GET_FMU_STATE, 0],
                &[SERIALIZE, 0, 0],
                &[DESERIALIZE, 1, 0],
                &[SET_FMU_STATE, 1],
                &ts,
                &[SET_FMU_STATE, 0, FREE_FMU_STATE, 0, FREE_FMU_STATE, 1],
            ]),
        ),
        ("optional_functions", run(&[&optional, &extra, &ts])),
        (
            "two_instances_and_reset",
            run(&[
                &[SELECT_INSTANCE, 1],
                &start,
                &ts,
                &[SELECT_INSTANCE, 0, RESET, DEBUG_LOGGING, 7],
                &start[2..],
                &ts,
                &[FOREIGN_OBJECT, 0, 0, FOREIGN_OBJECT, 0, 2],
            ]),
        ),
    ];
    let booleans = booleans_on(fmu);
    if !booleans.is_empty() {
        let steps = steps::<V>(&[H_TS, H_25, H_TS, H_37]);
        seeds.push(("booleans_on", join(&[&begin::<V>(&booleans), &steps, &END])));
    }
    if V::N_VALUES {
        seeds.push((
            "other_functions_stepping",
            join(&[&start, &ts, &[VERSION_EXTRA]]),
        ));
        seeds.push((
            "other_functions_instantiated",
            vec![INSTANTIATE, 0, VERSION_EXTRA],
        ));
        // Each of doStep's four outputs NULL, then all of them.
        let null = |bits: u8| vec![DO_STEP, bits << 2, H_TS];
        let nulls: Vec<u8> = [1, 2, 4, 8, 15].into_iter().flat_map(null).collect();
        seeds.push(("step_outputs_null", join(&[&start, &nulls, &ts, &END])));
    }
    seeds
}

/// The sessions whose last states are the templates of [`crate::run_fmu_state`]'s re-signed
/// modes and the seeds of its raw and wrapped modes: the first two seeds of
/// [`api_sequence_seeds`] and the Boolean one, each without its end, then a state got and
/// serialized.
pub(crate) fn state_sessions<V: Fmi>(fmu: &Fmu<V>) -> Vec<(&'static str, Vec<u8>)> {
    api_sequence_seeds(fmu)
        .into_iter()
        .filter(|(name, _)| matches!(*name, "normal_run" | "irregular_steps" | "booleans_on"))
        .map(|(name, mut sequence)| {
            sequence.truncate(sequence.len() - END.len());
            sequence.extend_from_slice(&[GET_FMU_STATE, 0, SERIALIZE, 0, 0]);
            (name, sequence)
        })
        .collect()
}

/// Seed inputs of [`crate::run_fmu_state`] for `fmu`: real serialized states, each raw and as
/// a wrapped payload; each template re-signed unchanged (byte and JSON mode), and a few JSON
/// mutations (a number zeroed, a node dropped, a value nulled).
pub fn fmu_state_seeds<V: Fmi>(fmu: &Fmu<V>) -> Vec<(String, Vec<u8>)> {
    let mut seeds = Vec::new();
    for (name, sequence) in state_sessions(fmu).into_iter().take(2) {
        let bytes = serialized_state_after(fmu, &sequence);
        assert!(
            !bytes.is_empty(),
            "{}: seed {name} gives no state",
            fmu.name
        );
        if let Some((_, payload)) = state::split(&bytes) {
            seeds.push((
                format!("{name}_payload"),
                [&[mode::WRAPPED][..], payload].concat(),
            ));
        }
        seeds.push((
            format!("{name}_raw"),
            [&[mode::RAW][..], &bytes[..]].concat(),
        ));
    }
    for t in 0..fmu.templates().len() as u8 {
        seeds.push((format!("resigned_{t}"), vec![mode::BYTE_EDITS, t]));
        seeds.push((format!("json_unchanged_{t}"), vec![mode::JSON, t]));
        for (what, node, kind) in [("zero", 7u8, 0u8), ("drop", 5, 15), ("null", 9, 5)] {
            seeds.push((
                format!("json_{what}_{t}"),
                vec![mode::JSON, t, node, 0, kind],
            ));
        }
    }
    seeds
}

/// Writes the seeds of both targets of `fmu` into `fuzz/corpus/<target>/seed_*` under
/// `repo_root` (existing files are kept).
pub fn write_seed_corpus<V: Fmi>(
    repo_root: &Path,
    fmu: &Fmu<V>,
    api_target: &str,
    state_target: &str,
) -> std::io::Result<()> {
    let write = |target: &str, name: &str, bytes: &[u8]| -> std::io::Result<()> {
        let dir = repo_root.join("fuzz").join("corpus").join(target);
        std::fs::create_dir_all(&dir)?;
        std::fs::write(dir.join(format!("seed_{name}")), bytes)
    };
    for (name, bytes) in api_sequence_seeds(fmu) {
        write(api_target, name, &bytes)?;
    }
    for (name, bytes) in fmu_state_seeds(fmu) {
        write(state_target, &name, &bytes)?;
    }
    Ok(())
}
