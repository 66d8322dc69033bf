#!/usr/bin/env bash
# The same closed loop in three co-simulation masters, timed as whole runs in one invocation:
#   fopid sim (this project's Rust master, --algorithm jacobi like the others), OSP libcosim (through libcosimpy) and FMPy's
#   simulate_ssp, each on target/fmu/pmsm_speed_loop.ssp (both FMUs, C1, 1000 rpm step) for
#   100,000 communication steps of 1e-4 s (10 s of simulated time).
# A whole run counts from the command (or call) to its end: loading the archive, extracting the
# FMUs, instantiating, initializing, stepping and freeing; `fopid sim` is timed as a process.
# Prints the wall time of each (best of REPEAT runs, default 3) and the ratios.
#
#   bash bench/peers/run.sh [REPEAT]
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
repeat=${1:-3}

echo "==== build and pack ===="
cargo build --release -p tools
target/release/fopid pack
bash scripts/venv.sh

echo "==== timing (best of $repeat) ===="
REPEAT="$repeat" target/venv/bin/python bench/peers/peers.py
