#!/usr/bin/env bash
# The estimation sweep (paper section 3.1, 79,040 design points by default) as a Slurm array job
# with a merge job that depends on it.
#
# Run it on the login node from the repository root, after `cargo build --release -p tools`:
#
#   bash docs/slurm_sweep.sh [--shards N] [--cpus C] [--dir DIR] [--out FILE] [GRID OPTIONS]
#
#   --shards N   array tasks, each computing one contiguous share of the grid (default 32)
#   --cpus C     CPUs per array task (default 2). Slurm never starts a task that asks for more
#                CPUs than one node has: it pends forever. Check with `sinfo -o "%n %c"`.
#   --dir DIR    folder for the shard CSVs and the job logs (default sweep_shards); created here,
#                before sbatch, because Slurm cannot open an --output file in a missing folder
#                and every task would die at once
#   --out FILE   the merged sweep (default data/sweep_paper.csv)
#   GRID OPTIONS `--tau1 LIST --tau2 LIST --wc LIST --pm LIST` as for `fopid sweep`, given to
#                every shard and to the merge; `--k K` (plant gain) to every shard
#   Any other option before `--` is handed to both sbatch calls (e.g. --partition=P, --time=T).
#
# Each array task runs `fopid sweep --shard I/N` (I = SLURM_ARRAY_TASK_ID in 1..=N) with
# RAYON_NUM_THREADS = its CPUs; the merge job (`--dependency=afterok`) runs `fopid sweep merge`,
# which checks that every design point is present exactly once and writes a CSV byte-identical to
# a single-machine `fopid sweep` over the same grid (scripts/slurm_check.sh checks that on a
# one-node cluster). It prints the two job ids. Then, when the merge is done:
#
#   target/release/fopid fit data/sweep_paper.csv --out data/estimation_model.json
#
# The same file is also the batch script: under Slurm (SLURM_JOB_ID set) it runs one shard or
# the merge, as the submitting call arranged through the environment.
set -euo pipefail

run_shard() {
    local grid=() plant_gain=()
    read -r -a grid <<<"${SWEEP_GRID:-}"
    read -r -a plant_gain <<<"${SWEEP_K:-}"
    local i=${SLURM_ARRAY_TASK_ID:?a shard runs as an array task}
    local n=${SWEEP_SHARDS:?SWEEP_SHARDS is set by the submitting call}
    # Zero-padded names so that the shell glob lists shards in order (merge does not need it).
    local out
    out=$(printf "%s/shard_%04d.csv" "$SWEEP_DIR" "$i")
    export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
    exec "$FOPID" sweep "${grid[@]}" "${plant_gain[@]}" --shard "$i/$n" --out "$out"
}

run_merge() {
    local grid=()
    read -r -a grid <<<"${SWEEP_GRID:-}"
    shopt -s nullglob
    local shards=("$SWEEP_DIR"/shard_*.csv)
    if ((${#shards[@]} != SWEEP_SHARDS)); then
        echo "slurm_sweep: expected $SWEEP_SHARDS shard files in $SWEEP_DIR, found ${#shards[@]}" >&2
        exit 1
    fi
    mkdir -p "$(dirname "$SWEEP_OUT")"
    exec "$FOPID" sweep merge "${shards[@]}" "${grid[@]}" --out "$SWEEP_OUT"
}

if [[ -n "${SLURM_JOB_ID:-}" ]]; then
    case "${SWEEP_ROLE:-}" in
        shard) run_shard ;;
        merge) run_merge ;;
        *)
            echo "slurm_sweep: submit with 'bash docs/slurm_sweep.sh ...', not sbatch directly" >&2
            exit 2
            ;;
    esac
fi

shards=32
cpus=2
dir=sweep_shards
out=data/sweep_paper.csv
grid=()
plant_gain=()
sbatch_options=()
while (($#)); do
    case "$1" in
        --shards) shards=$2; shift 2 ;;
        --cpus) cpus=$2; shift 2 ;;
        --dir) dir=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        --tau1 | --tau2 | --wc | --pm | --k)
            if [[ $# -lt 2 || -z "$2" || "$2" == *[[:space:]]* ]]; then
                echo "slurm_sweep: $1 needs one value without spaces" >&2
                exit 2
            fi
            if [[ "$1" == --k ]]; then
                plant_gain=("$1" "$2")
            else
                grid+=("$1" "$2")
            fi
            shift 2
            ;;
        -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
        --) shift; sbatch_options+=("$@"); break ;;
        *) sbatch_options+=("$1"); shift ;;
    esac
done
if ! [[ "$shards" =~ ^[1-9][0-9]*$ && "$cpus" =~ ^[1-9][0-9]*$ ]]; then
    echo "slurm_sweep: --shards and --cpus take positive integers" >&2
    exit 2
fi

fopid=${FOPID:-target/release/fopid}
if [[ ! -x "$fopid" ]]; then
    echo "slurm_sweep: $fopid not found; build it first: cargo build --release -p tools" >&2
    exit 1
fi
mkdir -p "$dir"
# Leftover shards of an earlier run would be merged with the new ones.
rm -f "$dir"/shard_*.csv

# Absolute paths: the jobs run in the submit directory, but their script is a spooled copy.
export FOPID
FOPID=$(realpath "$fopid")
export SWEEP_DIR SWEEP_OUT SWEEP_SHARDS SWEEP_GRID SWEEP_K SWEEP_ROLE
SWEEP_DIR=$(realpath "$dir")
SWEEP_OUT=$(realpath -m "$out")
SWEEP_SHARDS=$shards
SWEEP_GRID="${grid[*]}"
SWEEP_K="${plant_gain[*]}"

SWEEP_ROLE=shard
array_job=$(sbatch --parsable --export=ALL --job-name=fopid-sweep --array="1-$shards" \
    --cpus-per-task="$cpus" --output="$SWEEP_DIR/slurm_%A_%a.log" "${sbatch_options[@]}" "$0")
array_job=${array_job%%;*}
SWEEP_ROLE=merge
merge_job=$(sbatch --parsable --export=ALL --job-name=fopid-sweep-merge --cpus-per-task=1 \
    --dependency="afterok:$array_job" --output="$SWEEP_DIR/slurm_merge_%j.log" \
    "${sbatch_options[@]}" "$0")
merge_job=${merge_job%%;*}
echo "array job $array_job ($shards tasks, $cpus CPUs each), merge job $merge_job -> $SWEEP_OUT"
