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

section "system packages"
# fmi-interop's tests build the `fmi` crate (rust-fmi), whose fmi-sys generates its bindings
# with bindgen at build time and needs libclang. Installed with apt when missing.
if ! ldconfig -p 2>/dev/null | grep -q 'libclang\(-[0-9.]*\)\?\.so'; then
    echo "test.sh: installing libclang-dev (needed by bindgen for rust-fmi)"
    if [[ "$(id -u)" == 0 ]]; then apt_get=(apt-get); else apt_get=(sudo apt-get); fi
    DEBIAN_FRONTEND=noninteractive "${apt_get[@]}" install -y -q libclang-dev \
        || { "${apt_get[@]}" update -q && DEBIAN_FRONTEND=noninteractive "${apt_get[@]}" install -y -q libclang-dev; }
fi

# Background jobs: a script run in a session of its own (so that a failing step stops it with
# this one), its output kept in a file and printed when it is waited for.
declare -A beside_pid=() beside_log=()
start_beside() { # start_beside SCRIPT
    beside_log[$1]="$(mktemp "${TMPDIR:-/tmp}/fopid-test.XXXXXX")"
    setsid bash "$1" >"${beside_log[$1]}" 2>&1 &
    beside_pid[$1]=$!
}
wait_beside() { # wait_beside SCRIPT: prints its output; stops here if it failed
    local status=0
    wait "${beside_pid[$1]}" || status=$?
    unset 'beside_pid[$1]'
    cat "${beside_log[$1]}"
    ((status == 0)) || { echo "test.sh: $1 failed ($status)" >&2; exit 1; }
}
trap 'for pid in "${beside_pid[@]}"; do kill -- "-$pid" 2>/dev/null; done
      rm -f "${beside_log[@]}"' EXIT

# The Python venv is mostly waiting for downloads: it is made in the background while cargo
# builds, and waited for before the Rust tests (fmi-abi reads the FMI 2.0 and 3.0 headers in FMPy's
# wheel).
start_beside scripts/venv.sh

section "cargo build --release -p tools"
# What the README's demo (`cargo run --release -p tools`) builds: fopid and the FMU libraries,
# every dependency with the features the test build resolves too (nothing here after the demo).
cargo build --release -p tools

section "pack FMUs into target/fmu/ (FMI 2.0) and target/fmu/fmi3/ (FMI 3.0)"
# Pack's own `cargo build -p tools -p <FMU crates>` finds everything fresh.
target/release/fopid pack

section "pack the export layer's example models into target/fmu/examples/ (fopid pack --manifest-path)"
# What a user of the layer does with a crate of their own; the examples are workspace members,
# so this builds in target/release too (alone each selects its own features: a few crates
# compile once more).
for example in examples/*/Cargo.toml; do
    target/release/fopid pack --manifest-path "$example" --out target/fmu/examples
done

# Before the Rust tests: fmi-abi checks its types against the FMI 2.0 and 3.0 headers in FMPy's wheel.
section "Python venv (target/venv, started before the build; the time here is what is left)"
wait_beside scripts/venv.sh

section "cargo test --workspace --release"
# The libraries and binaries are those of the build above: the test build resolves the same
# dependency features (feature-union, tools' dependencies), so only test targets, the
# dev-dependencies and the workspace crates tools does not use compile here.
cargo test --workspace --release

section "benchmarks, smoke run (each criterion benchmark once, no timing)"
# Speed is measured by `cargo bench` and bench/, never asserted; this only keeps the benches
# building and running.
cargo test --workspace --release --benches

section "the Slurm check, pytest and valgrind start beside the builds below (output when they end)"
# They use about one core each in turn, the three builds below both: side by side they take
# about a minute less.
start_beside scripts/single_core_checks.sh

section "cargo package of the FMU export layer (offline, the crates verified together)"
# The crates a model outside this workspace builds on, each packed as a registry would get it
# and built from its packed sources alone. Named in one command, so that cargo verifies each
# against the others' packed versions (a local overlay registry) before any is published; every
# dependency is in the cargo cache after the builds above. The verification builds the dev
# profile, which nothing else here uses: without debug info, as nothing runs it. --allow-dirty:
# this checks the sources as they are, it publishes nothing.
CARGO_PROFILE_DEV_DEBUG=0 cargo package --offline --allow-dirty \
    -p atomic-write -p fmi-abi -p model-description -p fmi-export-derive -p fmi-export -p fmu-package

section "cargo doc of the layer crates, warnings denied"
# --release: rustdoc reuses the build scripts and proc macros of the release builds above.
RUSTDOCFLAGS="-D warnings" cargo doc --release --offline --no-deps \
    -p atomic-write -p fmi-abi -p model-description -p fmi-export-derive -p fmi-export -p fmu-package

section "rust-fmi imports the FMUs (fmi-interop, a workspace of its own)"
# The importer's own profile (dev, no debug info): it only loads the release FMUs and steps them,
# and an unoptimised build of rust-fmi's dependency tree takes a fraction of an optimised one.
FOPID_REQUIRE_ALL=1 cargo test --manifest-path fmi-interop/Cargo.toml --target-dir target/interop

section "the Slurm check, pytest and valgrind (scripts/single_core_checks.sh; the time here is what was left)"
wait_beside scripts/single_core_checks.sh

section "all tests passed in $((SECONDS - start)) s"
