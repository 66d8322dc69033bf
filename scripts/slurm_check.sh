#!/usr/bin/env bash
# The distributed sweep on a real Slurm cluster: installs slurm-wlm and munge (Debian packages)
# when missing, starts a private one-node cluster on localhost (munged, slurmctld, slurmd with
# their configuration, keys, state and logs in one temporary folder; nothing under /etc is
# changed), submits docs/slurm_sweep.sh on a small grid (array job + merge job depending on it),
# and checks that the merged CSV is byte-identical to a single-machine `fopid sweep` on the same
# grid. Every daemon it started is stopped by its process id on exit (also on errors and Ctrl-C);
# every wait is bounded. Needs root (as in CI) and the release build of `fopid`.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

# A 24-point grid in 3 shards: a few seconds of sweep, enough to exercise sharding and merge.
GRID=(--tau1 90,120 --tau2 8000,10000 --wc 40,50 --pm 45,50,55)
SHARDS=3
# Whole-run bound (s): start-up, jobs and shutdown; each wait below has its own smaller bound.
DEADLINE=$((SECONDS + 300))

log() { printf 'slurm_check: %s\n' "$*"; }
fail() {
    log "FAILED: $*"
    exit 1
}

if [[ $(id -u) -ne 0 ]]; then
    fail "needs root (it starts munged as user munge and slurmd as root)"
fi
fopid="$root/target/release/fopid"
[[ -x "$fopid" ]] || fail "$fopid is missing: run cargo build --release -p tools"

# ---- install ---------------------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    log "installing slurm-wlm and munge"
    # The packages' init scripts must not start system daemons: a policy-rc.d that denies, only
    # for the time of the install, unless the machine already has one.
    policy=/usr/sbin/policy-rc.d
    own_policy=0
    if [[ ! -e $policy ]]; then
        printf '#!/bin/sh\nexit 101\n' >"$policy"
        chmod 755 "$policy"
        own_policy=1
    fi
    export DEBIAN_FRONTEND=noninteractive
    install_status=0
    {
        timeout 600 apt-get update -qq &&
            timeout 900 apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
    } || install_status=$?
    if ((own_policy)); then
        rm -f "$policy"
    fi
    ((install_status == 0)) || fail "apt-get could not install slurm-wlm and munge (status $install_status)"
fi
getent passwd munge >/dev/null || fail "the munge package did not create the user munge"

# ---- the private cluster ---------------------------------------------------------------------
work=$(mktemp -d /tmp/fopid-slurm-check.XXXXXX)
pids=()
job_ids=()

cleanup() {
    local status=$?
    set +e
    if ((${#job_ids[@]})) && [[ -n "${SLURM_CONF:-}" ]]; then
        scancel "${job_ids[@]}" 2>/dev/null
        # Give slurmd a moment to end the job steps it started.
        for _ in $(seq 1 20); do
            [[ -z "$(squeue -h -j "$(IFS=,; echo "${job_ids[*]}")" 2>/dev/null)" ]] && break
            sleep 0.5
        done
    fi
    # Reverse start order: slurmd, slurmctld, munged.
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        kill "${pids[i]}" 2>/dev/null
    done
    for pid in "${pids[@]}"; do
        for _ in $(seq 1 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        if kill -0 "$pid" 2>/dev/null; then
            kill -KILL "$pid" 2>/dev/null
        fi
        wait "$pid" 2>/dev/null
    done
    if ((status != 0)); then
        for file in "$work"/*.log "$work"/jobs/shards/*.log; do
            [[ -f $file ]] || continue
            echo "---- last lines of $file ----"
            tail -n 20 "$file"
        done
    fi
    rm -rf "$work"
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

host=$(hostname -s)
cpus=$(nproc)
# Unused ports well away from the default 6817/6818, so a system Slurm would not be disturbed.
ports=()
for port in $(seq 16817 16899); do
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
        ports+=("$port")
    fi
    ((${#ports[@]} == 2)) && break
done
((${#ports[@]} == 2)) || fail "no two free TCP ports in 16817-16899"

# munged (user munge) must reach its own folder inside.
chmod 755 "$work"
mkdir -p "$work/munge" "$work/state" "$work/spool"
chown munge: "$work/munge"
chmod 755 "$work/munge"  # the socket folder must be searchable by all
# A fresh key for this cluster only.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chown munge: "$work/munge/munge.key"
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"

cat >"$work/slurm.conf" <<EOF
ClusterName=fopidcheck
SlurmctldHost=$host
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=10 State=UP
EOF
export SLURM_CONF="$work/slurm.conf"

log "starting munged, slurmctld and slurmd on $host ($cpus CPUs, ports ${ports[*]})"
# Foreground mode (-F / -D) in the background: $! is the daemon itself.
setpriv --reuid=munge --regid=munge --init-groups \
    munged -F --key-file="$work/munge/munge.key" --socket="$socket" \
    --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" \
    --log-file="$work/munge/munged.log" >"$work/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do
    [[ -S $socket ]] && break
    kill -0 "${pids[0]}" 2>/dev/null || fail "munged exited (see its log)"
    sleep 0.1
done
[[ -S $socket ]] || fail "munged did not open $socket within 5 s"
timeout 10 munge -S "$socket" -n | timeout 10 unmunge -S "$socket" >/dev/null ||
    fail "munge round trip failed"

slurmctld -D -f "$SLURM_CONF" >"$work/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/slurmd.out.log" 2>&1 &
pids+=($!)

wait_for() { # wait_for SECONDS DESCRIPTION COMMAND...
    local bound=$1 what=$2
    shift 2
    local until=$((SECONDS + bound))
    # Not redirected: a condition that fails the check must be able to say why.
    while ! "$@"; do
        for pid in "${pids[@]}"; do
            kill -0 "$pid" 2>/dev/null || fail "a daemon (pid $pid) exited while waiting for $what"
        done
        ((SECONDS < until && SECONDS < DEADLINE)) || fail "timed out after ${bound} s waiting for $what"
        sleep 1
    done
}
ctld_answers() { timeout 10 scontrol ping >/dev/null 2>&1; }
node_idle() { [[ "$(timeout 10 sinfo -h -n "$host" -o %T 2>/dev/null)" == idle* ]]; }
wait_for 60 "slurmctld to answer" ctld_answers
wait_for 60 "node $host to be idle" node_idle
log "cluster up: $(timeout 10 sinfo -h -o '%P %D %c %T')"

# ---- the sweep on Slurm ----------------------------------------------------------------------
shards_dir="$work/jobs/shards"
merged="$work/jobs/merged.csv"
# The array tasks ask for 1 CPU each (2 would fit too on a 2-CPU node, but then only one runs at
# a time); the submitting script creates $shards_dir before sbatch.
submitted=$(bash docs/slurm_sweep.sh --shards "$SHARDS" --cpus 1 --dir "$shards_dir" \
    --out "$merged" "${GRID[@]}" --time=5)
echo "$submitted"
read -r array_job merge_job < <(sed -E 's/^array job ([0-9]+) .* merge job ([0-9]+) .*/\1 \2/' <<<"$submitted")
[[ "$array_job" =~ ^[0-9]+$ && "$merge_job" =~ ^[0-9]+$ ]] || fail "cannot read the job ids"
job_ids=("$array_job" "$merge_job")

jobs_done() {
    local queued
    queued=$(timeout 10 squeue -h -j "$array_job,$merge_job" -o '%i %T %r' 2>/dev/null)
    if grep -q DependencyNeverSatisfied <<<"$queued"; then
        timeout 10 scontrol show job "$array_job" | grep -E 'JobId|JobState|ExitCode' >&2
        fail "an array task failed, so the merge job can never run"
    fi
    [[ -z "$queued" ]]
}
wait_for 180 "the array and merge jobs to finish" jobs_done
# Finished jobs stay known to slurmctld for MinJobAge (300 s): every task and the merge must have
# completed with exit code 0.
states=$(for job in "$array_job" "$merge_job"; do
    timeout 10 scontrol show job "$job"
done 2>&1 | grep -oE 'JobState=[A-Z_]+|ExitCode=[0-9]+:[0-9]+' || true)
completed=$(grep -c 'JobState=COMPLETED' <<<"$states" || true)
((completed == SHARDS + 1)) || { echo "$states"; fail "expected $((SHARDS + 1)) completed jobs, got $completed"; }
if grep -E 'ExitCode=' <<<"$states" | grep -vq 'ExitCode=0:0'; then
    echo "$states"
    fail "a job exited with a non-zero code"
fi
for log_file in "$shards_dir"/slurm_*.log; do
    if grep -qE "(^|: )error: " "$log_file"; then
        cat "$log_file"
        fail "a job reported an error ($log_file)"
    fi
done
[[ -f "$merged" ]] || fail "the merge job wrote no $merged (logs in $shards_dir)"
shard_count=$(find "$shards_dir" -name 'shard_*.csv' | wc -l)
((shard_count == SHARDS)) || fail "expected $SHARDS shard files, found $shard_count"

# ---- the same grid on one machine ------------------------------------------------------------
single="$work/single.csv"
timeout 300 "$fopid" sweep "${GRID[@]}" --out "$single" 2>/dev/null
rows=$(($(wc -l <"$single") - 1))
if cmp -s "$merged" "$single"; then
    log "merged Slurm result is byte-identical to the single-machine sweep:"
    sha256sum "$merged" "$single" | sed "s|$work/||"
    log "$rows design points from $SHARDS array tasks"
else
    diff "$merged" "$single" | head -20
    fail "the merged Slurm result differs from the single-machine sweep"
fi
log "passed"
