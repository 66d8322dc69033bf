#!/usr/bin/env bash
# Closed-loop speed comparison, measured in one run on this machine:
#   (a) the Rust master `cosim` stepping both FMUs      } cargo bench -p cosim --bench closed_loop
#   (c) the in-process loop (no FMI, fopid::sim)        }
#   (b) the FMPy loop of tests/python over the same FMUs  (bench_fmpy.py)
# and prints steps/s for each and the ratios (a)/(b), (a)/(c).
#
# Convention with the criterion bench: each benchmark declares Throughput::Elements(steps), one
# element = one closed-loop communication step; the bench whose id contains "fmu" or "master" is
# (a), the one containing "in_process" is (c) (today closed_loop_1s_at_1e-4/a_rust_master_on_fmus
# and closed_loop_1s_at_1e-4/c_in_process_no_fmi). Only results written by this run are read.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"

echo "==== build and pack ===="
cargo build --release -p tools
cargo run --release -p tools -- pack
bash scripts/venv.sh

echo "==== (a), (c): cargo bench -p cosim --bench closed_loop ===="
# Only results written by this run count: target/criterion also keeps other benches' and
# earlier runs' results (possibly under ids that no longer exist).
marker="$(mktemp)"
trap 'rm -f "$marker"' EXIT
cargo bench -p cosim --bench closed_loop

echo "==== (b): FMPy loop ===="
fmpy_line="$(target/venv/bin/python bench/closed_loop/bench_fmpy.py)"
echo "$fmpy_line"

echo "==== comparison ===="
FMPY_LINE="$fmpy_line" MARKER="$marker" target/venv/bin/python - <<'PY'
import json, os, re, sys
from pathlib import Path

since = os.stat(os.environ["MARKER"]).st_mtime

fmpy = float(re.search(r"steps_per_second=([0-9.eE+-]+)", os.environ["FMPY_LINE"]).group(1))
rates = {}
for bench in Path("target/criterion").rglob("new/benchmark.json"):
    if bench.stat().st_mtime < since:
        continue  # not from this run
    info = json.loads(bench.read_text())
    estimates = json.loads((bench.parent / "estimates.json").read_text())
    elements = (info.get("throughput") or {}).get("Elements")
    if not elements:
        print(f"skipping {info['full_id']}: no Throughput::Elements", file=sys.stderr)
        continue
    mean_ns = estimates["mean"]["point_estimate"]
    rates[info["full_id"]] = elements / (mean_ns * 1e-9)

for name, rate in sorted(rates.items()):
    print(f"{name:50s} {rate:14.1f} steps/s")
print(f"{'(b) fmpy_loop':50s} {fmpy:14.1f} steps/s")
master = [r for n, r in rates.items() if ("fmu" in n or "master" in n) and "in_process" not in n]
in_process = [r for n, r in rates.items() if "in_process" in n]
if not master:
    sys.exit("no (a) bench (id containing 'fmu' or 'master') with Throughput::Elements found")
a = max(master)
print(f"(a)/(b) Rust master vs FMPy loop: {a / fmpy:.1f}x (target >= 30x)")
if in_process:
    print(f"(a)/(c) Rust master vs in-process loop: {a / max(in_process):.3f}")
else:
    print("(c) missing: no bench id containing 'in_process'")
PY
