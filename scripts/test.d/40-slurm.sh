#!/usr/bin/env bash
# The stability map on a real Slurm cluster of one node (this machine): installs Debian's
# slurm-wlm and munge, starts munged, slurmctld and slurmd on a configuration of its own
# (nothing under /etc is changed), submits examples/slurm/ for a 12 × 12 map in 4 shards and
# checks that
#   1. the merge job (afterok on the array) writes bitwise the map of a single `muav sweep`;
#   2. after a task killed partway (its merge job never runs), resubmitting the same array
#      completes the map with --resume, reusing the killed task's finished cells, bitwise
#      the same map again.
# Stops every daemon it started. Skips (with a message) where packages cannot be installed.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD

skip() {
    echo "slurm: skipped: $*"
    echo "slurm: 0 passed, 0 failed, 1 skipped"
    exit 0
}

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    [ "$(id -u)" = 0 ] || skip "slurm-wlm is not installed and installing it needs root"
    command -v apt-get >/dev/null || skip "slurm-wlm is not installed and there is no apt-get"
    echo "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge; } >/tmp/muav-slurm-apt.log 2>&1; then
        tail -5 /tmp/muav-slurm-apt.log
        skip "apt-get could not install slurm-wlm and munge"
    fi
fi
[ "$(id -u)" = 0 ] || skip "the daemons of a test cluster run as root here"

# the binary that the test suite (run before the stages) built and tested
cargo build --profile python-ci --bin muav --quiet
muav=$root/target/python-ci/muav
work=$(mktemp -d /tmp/muav-slurm.XXXXXX)
chmod 755 "$work" # munged wants its socket's directories open to all
host=$(hostname -s)
mkdir -p "$work"/{state,spool,log,run/munge}
chmod 755 "$work/run/munge"

pids=()
cleanup() {
    if [ -n "${SLURM_CONF:-}" ]; then
        scancel --full --quiet --user=root 2>/dev/null || true
        for _ in $(seq 30); do
            [ -z "$(squeue -h 2>/dev/null)" ] && break
            sleep 1
        done
    fi
    for p in "${pids[@]}"; do
        kill "$p" 2>/dev/null || true
    done
    for p in "${pids[@]}"; do
        for _ in $(seq 50); do
            kill -0 "$p" 2>/dev/null || break
            sleep 0.1
        done
        kill -9 "$p" 2>/dev/null || true
    done
    rm -rf "$work"
}
trap cleanup EXIT

# munge: its own key and socket
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge.key"
socket=$work/run/munge/munge.socket.2
munged --foreground --force --socket="$socket" --key-file="$work/munge.key" \
    --log-file="$work/log/munged.log" --pid-file="$work/run/munged.pid" \
    --seed-file="$work/run/munged.seed" >"$work/log/munged.out" 2>&1 &
pids+=($!)

# a one-node cluster on localhost
cat >"$work/slurm.conf" <<EOF
ClusterName=muavtest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2,bf_interval=1
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
slurmctld -D -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
pids+=($!)

state=""
for _ in $(seq 60); do
    state=$(sinfo -h -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 1
done
if [ "$state" != idle ]; then
    tail -5 "$work"/log/*.log "$work"/log/*.out || true
    echo "slurm: the test cluster did not come up (node state '$state')"
    echo "slurm: 0 passed, 1 failed"
    exit 1
fi

map=(--x amplitude:0:3:12 --y frequency:0.5:30:12 --t-end 2)
passed=0
failed=0
check() { # name, command…
    local name=$1
    shift
    if "$@"; then
        echo "ok: $name"
        passed=$((passed + 1))
    else
        echo "FAILED: $name"
        failed=$((failed + 1))
    fi
}

# state of a job (the worst over an array's tasks): COMPLETED, FAILED, PENDING, …
job_state() {
    scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' '
}

# waits until job $1 has ended (at most $2 s); prints its final state
wait_job() {
    local s=""
    for _ in $(seq "$2"); do
        s=$(job_state "$1")
        case "$s" in *PENDING* | *RUNNING* | *CONFIGURING* | *COMPLETING* | "") sleep 1 ;; *) break ;; esac
    done
    echo "$s"
}

started=$(date +%s)
"$muav" sweep "${map[@]}" --out "$work/single" >/dev/null

# 1. the array and its merge job
export MUAV=$muav SHARDS=4 OUT=$work/map SBATCH_ARGS="--cpus-per-task=1"
read -r array merge < <(examples/slurm/submit.sh "${map[@]}")
s=$(wait_job "$merge" 300)
check "merge job after the array ($array, $merge): $s" [ "$s" = "COMPLETED " ]
check "merged map bitwise equal to a single sweep" cmp "$work/single/sweep.csv" "$work/map/sweep.csv"
check "merged heatmap bitwise equal" cmp "$work/single/heatmap.png" "$work/map/heatmap.png"

# 2. a task killed partway: task 2 runs under a wrapper that SIGKILLs it once 3 cells are on disk
cat >"$work/killing-muav" <<EOF
#!/usr/bin/env bash
[ "\$SLURM_ARRAY_TASK_ID" = 2 ] || exec "$muav" "\$@"
RAYON_NUM_THREADS=1 "$muav" "\$@" & child=\$!
csv="\$OUT/sweep_shard_2_of_\$SHARDS.csv"
while kill -0 \$child 2>/dev/null && [ "\$(cat "\$csv" 2>/dev/null | wc -l)" -lt 4 ]; do sleep 0.005; done
kill -9 \$child 2>/dev/null || true
exit 137
EOF
chmod +x "$work/killing-muav"
export OUT=$work/resumed MUAV=$work/killing-muav
read -r array merge < <(examples/slurm/submit.sh "${map[@]}")
for _ in $(seq 120); do
    case "$(job_state "$array")" in *PENDING* | *RUNNING* | *CONFIGURING* | *COMPLETING*) sleep 1 ;; *) break ;; esac
done
s=$(job_state "$merge")
check "a failed task holds the merge job back: array '$(job_state "$array")', merge '$s'" \
    [ "$s" = "PENDING " ]
scancel "$merge" || true
kept=$(($(wc -l <"$OUT/sweep_shard_2_of_4.csv") - 1))
export MUAV=$muav
read -r array merge < <(examples/slurm/submit.sh "${map[@]}")
s=$(wait_job "$merge" 300)
check "resubmitted array completes with --resume: $s" [ "$s" = "COMPLETED " ]
reused=$(sed -n 's/.*, \([0-9]*\) reused.*/\1/p' "$OUT"/slurm-"$array"_2.out)
check "the killed task reused its finished cells (${reused:-0} reused, $kept on disk at the kill)" \
    [ "${reused:-0}" -ge "$kept" ]
check "resumed map bitwise equal to a single sweep" cmp "$work/single/sweep.csv" "$OUT/sweep.csv"

echo "slurm: the stage took $(($(date +%s) - started)) s after the cluster came up"
echo "slurm: $passed passed, $failed failed"
[ "$failed" = 0 ]
