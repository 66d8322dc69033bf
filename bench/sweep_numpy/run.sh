#!/usr/bin/env bash
# Times the Rust sweep (`fopid sweep`, one thread) and the NumPy/SciPy sweep (sweep.py, the same
# method) on one sub-grid in one run, prints both wall times, their ratio and the largest
# relative difference of a_opt between the two. Python deps come from target/venv (created here
# if missing: python3 -m venv target/venv && target/venv/bin/pip install numpy scipy).
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=target/venv
if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import numpy, scipy" 2>/dev/null; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q numpy scipy
fi
cargo build -q --release -p tools
TAU1=${TAU1:-100,160}; TAU2=${TAU2:-8000}; WC=${WC:-40,56,70}; PM=${PM:-36,54}
OUT=$(mktemp -d)
t0=$(date +%s.%N)
target/release/fopid sweep --threads 1 --tau1 "$TAU1" --tau2 "$TAU2" --wc "$WC" --pm "$PM" --out "$OUT/rust.csv" 2>/dev/null
t1=$(date +%s.%N)
"$VENV/bin/python" bench/sweep_numpy/sweep.py --tau1 "$TAU1" --tau2 "$TAU2" --wc "$WC" --pm "$PM" --out "$OUT/numpy.csv" 2>/dev/null
t2=$(date +%s.%N)
"$VENV/bin/python" - "$OUT/rust.csv" "$OUT/numpy.csv" "$t0" "$t1" "$t2" <<'PY'
import csv, sys
rust = list(csv.DictReader(open(sys.argv[1])))
py = list(csv.DictReader(open(sys.argv[2])))
t0, t1, t2 = map(float, sys.argv[3:6])
worst = max(abs(float(r["a_opt"]) - float(p["a_opt"])) / float(p["a_opt"]) for r, p in zip(rust, py))
print(f"design points: {len(rust)}")
print(f"rust (1 thread): {t1 - t0:.2f} s   numpy/scipy: {t2 - t1:.2f} s   ratio numpy/rust: {(t2 - t1) / (t1 - t0):.1f}x")
print(f"largest relative difference of a_opt: {100 * worst:.3f} %")
PY
rm -rf "$OUT"
