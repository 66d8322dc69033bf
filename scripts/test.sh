#!/usr/bin/env bash
# THE test command of fopid-fmu: build everything, pack the FMUs, run the Rust tests, then the
# Python/FMPy suite against the packed FMUs. Works from a fresh clone, non-interactively (CI=true).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

start=$SECONDS
section_start=$SECONDS
section_name=""

# Prints the previous section's wall time, then the new section's banner.
section() {
    if [[ -n "$section_name" ]]; then
        printf '==== (%s: %d s) ====\n' "$section_name" "$((SECONDS - section_start))"
    fi
    section_name="$1"
    section_start=$SECONDS
    printf '\n==== %s ====\n' "$1"
}

section "cargo build --release --workspace"
cargo build --release --workspace

section "pack FMUs into target/fmu/"
cargo run --release -p tools -- pack

# Before the Rust tests: fmi3-abi checks its types against the FMI 3.0 headers in FMPy's wheel.
section "Python venv (target/venv)"
bash scripts/venv.sh

section "cargo test --workspace --release"
cargo test --workspace --release

section "benchmarks, smoke run (each criterion benchmark once, no timing)"
# Speed is measured by `cargo bench` and bench/, never asserted; this only keeps the benches
# building and running.
cargo test --workspace --release --benches

section "pytest tests/python (FMPy, validators, exact reference)"
# Every artefact was built above, so a missing one is a failure here, never a skip.
FOPID_REQUIRE_ALL=1 target/venv/bin/python -m pytest tests/python -q

section "all tests passed in $((SECONDS - start)) s"
