#!/usr/bin/env bash
# Slurm array job for the full estimation sweep (paper section 3.1, 79,040 design points).
#
# Each array task computes one contiguous share of the grid with `fopid sweep --shard I/N`
# (I = SLURM_ARRAY_TASK_ID in 1..=N); a final job merges the shares, checking that every design
# point is present exactly once, into a CSV byte-identical to a single-machine run.
#
#   sbatch docs/slurm_sweep.sh                    # N = 32 shares (the --array range below)
#   # when all tasks are done:
#   target/release/fopid sweep merge sweep_shards/shard_*.csv --out data/sweep_paper.csv
#   target/release/fopid fit data/sweep_paper.csv --out data/estimation_model.json
#
# Or chain the merge automatically:
#   jid=$(sbatch --parsable docs/slurm_sweep.sh)
#   sbatch --dependency=afterok:$jid --wrap \
#     "target/release/fopid sweep merge sweep_shards/shard_*.csv --out data/sweep_paper.csv"
#
# Build once on the login node first: cargo build --release -p tools
# Grid options (--tau1 --tau2 --wc --pm --k) given here must also be given to `sweep merge`.
#
#SBATCH --job-name=fopid-sweep
#SBATCH --array=1-32
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=sweep_shards/slurm_%A_%a.log

set -euo pipefail
N=${SLURM_ARRAY_TASK_COUNT:-32}
I=${SLURM_ARRAY_TASK_ID:?run this script with sbatch --array}
mkdir -p sweep_shards
# Zero-padded names so that the shell glob lists shards in order (merge does not need it).
OUT=$(printf "sweep_shards/shard_%04d.csv" "$I")
srun target/release/fopid sweep --shard "$I/$N" --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$OUT"
