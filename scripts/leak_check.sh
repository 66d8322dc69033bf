#!/usr/bin/env bash
# valgrind on `fopid sim` over the packed FMUs: the master loads, steps, frees and unloads both
# libraries; nothing of theirs (variable tables, registries, texts) may stay allocated after
# the unload ("definitely lost" 0) and no memory error may occur. Installs valgrind when missing.
# Usage: scripts/leak_check.sh [SYSTEM.ssd] (default: the shipped system)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

if ! command -v valgrind >/dev/null; then
    echo "leak_check.sh: installing valgrind"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind >/dev/null
fi

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
timeout 600 valgrind --leak-check=full --errors-for-leak-kinds=definite --error-exitcode=97 \
    target/release/fopid sim "${1:-systems/pmsm_speed_loop.ssd}" --stop 0.05 \
    --set controller.reference=1000 --input plant.load_torque=step:0.5:0.02:200 \
    >/dev/null 2>"$log" || { cat "$log"; echo "leak_check.sh: valgrind reported errors"; exit 1; }
grep -E "definitely lost|ERROR SUMMARY" "$log"
grep -q "definitely lost: 0 bytes in 0 blocks\|All heap blocks were freed" "$log"
echo "leak_check.sh: no memory error, nothing definitely lost"
