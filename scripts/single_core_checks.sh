#!/usr/bin/env bash
# The test command's checks that use about one core (or wait on daemons): the Slurm sweep, the
# Python/FMPy suite and the short valgrind run. scripts/test.sh runs this beside its last builds,
# which use both cores; run alone it needs what test.sh built before it (target/release/fopid,
# the packed FMUs in target/fmu/, the venv).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

step() { # step NAME COMMAND...: runs it and prints its wall time
    local name="$1" begin=$SECONDS
    shift
    printf '\n==== %s ====\n' "$name"
    "$@"
    printf '==== (%s: %d s) ====\n' "$name" "$((SECONDS - begin))"
}

# Installs slurm-wlm and munge when missing, starts private daemons on localhost, runs
# docs/slurm_sweep.sh on a 24-point grid and compares the merge byte for byte with `fopid sweep`;
# stops the daemons it started (by pid) and is bounded in time.
step "distributed sweep on a one-node Slurm cluster (scripts/slurm_check.sh)" \
    bash scripts/slurm_check.sh

# Every artefact was built before, so a missing one is a failure here, never a skip.
# test_pack_manifest.py builds one crate outside the workspace with `fopid pack --manifest-path`
# (offline, into target/pack-manifest-test, kept between runs).
step "pytest tests/python (FMPy, validators, exact reference)" \
    env FOPID_REQUIRE_ALL=1 target/venv/bin/python -m pytest tests/python -q

# memcheck over fopid sim and an FMPy loop over both FMUs (states, irregular steps, unload and
# reload): 0 errors and 0 bytes definitely lost in the project's code. About 30 s of CPU.
step "valgrind, short run (scripts/valgrind_check.sh --quick)" \
    bash scripts/valgrind_check.sh --quick
