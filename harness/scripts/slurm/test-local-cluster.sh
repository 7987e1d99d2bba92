#!/usr/bin/env bash
# A real one-node Slurm cluster on localhost, started here: submits a 4-task job array of
# `sss slab` shards and the dependent merge (submit.sh), waits for them, and checks that
# the merged JSON equals a single-machine run's, apart from "seconds".
#
#   SSS=/path/to/sss harness/scripts/slurm/test-local-cluster.sh
#
# Needs root. Installs slurmd, slurmctld, slurm-client and munge with apt-get when they
# are missing; where they cannot be installed it says SKIPPED and exits 0. The cluster
# is private to this run: its own slurm.conf, state, spool and log directories in a
# temporary directory, its own ports (SSS_SLURM_PORT, default 16817, and the next one),
# node and controller on 127.0.0.1. munged uses the system's key (/etc/munge/munge.key,
# created if absent) and socket; a munged that is already running is used and left
# running. The daemons started here are stopped by their PIDs on exit, also on failure.
# Without SSS it builds the sss binary with cargo.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
started_at=$SECONDS
say() { printf '[slurm-test %3ds] %s\n' "$((SECONDS - started_at))" "$*"; }
skip() {
    say "SKIPPED: $*"
    exit 0
}

if [ "$(id -u)" -ne 0 ]; then
    skip "needs root (to install and run slurmctld, slurmd and munged)"
fi

# --- packages -------------------------------------------------------------------------
need=()
for cmd in slurmctld slurmd sbatch sinfo squeue scontrol munged munge unmunge; do
    command -v "$cmd" >/dev/null 2>&1 || need+=("$cmd")
done
if [ "${#need[@]}" -gt 0 ]; then
    command -v apt-get >/dev/null 2>&1 || skip "missing ${need[*]} and no apt-get to install them"
    say "installing slurmd slurmctld slurm-client munge (missing: ${need[*]})"
    export DEBIAN_FRONTEND=noninteractive
    if ! { apt-get update -qq && apt-get install -y -qq slurmd slurmctld slurm-client munge; } \
        >/tmp/sss-slurm-apt.log 2>&1; then
        tail -n 5 /tmp/sss-slurm-apt.log | sed 's/^/    /'
        skip "could not install slurmd slurmctld slurm-client munge (log: /tmp/sss-slurm-apt.log)"
    fi
    for cmd in slurmctld slurmd sbatch munged; do
        command -v "$cmd" >/dev/null 2>&1 || skip "installed the packages but $cmd is still missing"
    done
fi
say "$(slurmctld -V), $(munged --version 2>&1 | awk '{print $1; exit}')"

# --- the sss binary -------------------------------------------------------------------
if [ -z "${SSS:-}" ]; then
    say "building sss (cargo build -p sss-harness --bin sss)"
    (cd "$repo" && cargo build -q -p sss-harness --bin sss)
    SSS="$(cd "$repo" && cargo metadata --format-version 1 --no-deps |
        sed -E 's/.*"target_directory":"([^"]*)".*/\1/')/debug/sss"
fi
[ -x "$SSS" ] || { echo "error: no sss binary at $SSS" >&2; exit 1; }

# --- a private cluster ----------------------------------------------------------------
work="$(mktemp -d /tmp/sss-slurm.XXXXXX)"
chmod 755 "$work"
mkdir -p "$work"/{state,spool,log,run}
pids=()
names=()
cleanup() {
    local status=$?
    trap - EXIT INT TERM
    local i
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        if kill -0 "${pids[$i]}" 2>/dev/null; then
            kill "${pids[$i]}" 2>/dev/null || true
            for _ in $(seq 50); do
                kill -0 "${pids[$i]}" 2>/dev/null || break
                sleep 0.1
            done
            kill -0 "${pids[$i]}" 2>/dev/null && kill -9 "${pids[$i]}" 2>/dev/null || true
            say "stopped ${names[$i]} (pid ${pids[$i]})"
        fi
    done
    if [ "$status" -ne 0 ]; then
        say "FAILED (status $status); logs kept in $work"
        for log in "$work"/log/*.log "$work"/log/*.out "$work"/run/logs/*.out; do
            [ -f "$log" ] || continue
            echo "---- $log (last 15 lines)"
            tail -n 15 "$log"
        done
    else
        rm -rf "$work"
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'say "failed at line $LINENO: $BASH_COMMAND"' ERR
trap 'exit 130' INT
trap 'exit 143' TERM

# Starts a daemon in the foreground of a background job (output to log/NAME.out) and
# records its PID.
start() {
    local name="$1"
    shift
    "$@" >"$work/log/$name.out" 2>&1 &
    pids+=("$!")
    names+=("$name")
}

# munge: the key, then munged as the munge user (unless one already answers).
if ! id munge >/dev/null 2>&1; then
    skip "the munge package installed no munge user"
fi
if [ ! -s /etc/munge/munge.key ]; then
    say "creating /etc/munge/munge.key"
    install -d -o munge -g munge -m 0700 /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    say "munged is already running: using it"
else
    install -d -o munge -g munge -m 0755 /run/munge
    install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
    start munged setpriv --reuid=munge --regid=munge --init-groups \
        munged --foreground --force
    for _ in $(seq 100); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.1
    done
    munge -n | unmunge >/dev/null || { echo "error: munged does not answer" >&2; exit 1; }
    say "munged up (pid ${pids[-1]})"
fi

host="$(hostname -s 2>/dev/null || uname -n | cut -d. -f1)"
cpus="$(nproc)"
port="${SSS_SLURM_PORT:-16817}"
export SLURM_CONF="$work/slurm.conf"
cat >"$SLURM_CONF" <<CONF
# A one-node test cluster for harness/scripts/slurm/test-local-cluster.sh.
ClusterName=sss-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MinJobAge=3600
KillWait=5
SlurmdTimeout=60
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

start slurmctld slurmctld -D -i -f "$SLURM_CONF"
sleep 0.5
start slurmd slurmd -D -f "$SLURM_CONF"
say "slurmctld (pid ${pids[-2]}) and slurmd (pid ${pids[-1]}) started; node $host, $cpus CPUs"

state=""
for _ in $(seq 120); do
    state="$(sinfo -h -N -n "$host" -o '%T' 2>/dev/null || true)"
    [ "$state" = "idle" ] && break
    sleep 0.5
done
[ "$state" = "idle" ] || { echo "error: node $host is '${state:-not known}', not idle" >&2; exit 1; }
say "sinfo: node $host idle"

# --- the run --------------------------------------------------------------------------
# 60000 photons = 15 chunks in 4 shards (4, 4, 3 + … uneven), all three methods.
args=(--method all --photons 60000 --seed 7 --bins 100)
say "single-machine run: sss slab ${args[*]}"
"$SSS" slab "${args[@]}" --quiet --json >"$work/single.json"

say "submitting 4 shards and the merge"
out="$("$here/submit.sh" -n 4 -d "$work/run" -s "$SSS" -- "${args[@]}")"
echo "$out" | sed 's/^/    /'
ids="$(echo "$out" | tail -n 1)"
array="$(echo "$ids" | sed -E 's/.*array=([0-9]+).*/\1/')"
merge="$(echo "$ids" | sed -E 's/.*merge=([0-9]+).*/\1/')"

job_state() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | tr '\n' ' '; }
deadline=$((SECONDS + ${SSS_SLURM_TIMEOUT:-300}))
while :; do
    ms="$(job_state "$merge")"
    case "$ms" in
        *COMPLETED*) break ;;
        *FAILED* | *CANCELLED* | *TIMEOUT* | *NODE_FAIL* | *OUT_OF_MEMORY*)
            echo "error: merge job $merge: $ms (array: $(job_state "$array"))" >&2
            exit 1
            ;;
    esac
    if [ "$SECONDS" -ge "$deadline" ]; then
        echo "error: timed out; merge job $merge: $ms; array: $(job_state "$array")" >&2
        squeue >&2 || true
        exit 1
    fi
    sleep 0.5
done
say "array job $array: $(job_state "$array"); merge job $merge: $ms"
scontrol -o show job "$array" |
    sed -E 's/^JobId=([0-9]+) .*ArrayTaskId=([0-9]+) .*JobState=([A-Z_]+) .* NodeList=([^ ]+).*/    task \2 (job \1): \3 on \4/' |
    sort -t' ' -k2n || true
ls -l "$work/run" | sed 's/^/    /'
for log in "$work"/run/logs/slab-*.out; do sed 's/^/    /' "$log"; done

# --- the check ------------------------------------------------------------------------
strip() { sed -E 's/"seconds":[-0-9.eE+]+,?//g; s/,([]}])/\1/g' "$1"; }
if [ "$(strip "$work/single.json")" != "$(strip "$work/run/merged.json")" ]; then
    echo "error: the merged JSON differs from the single run's" >&2
    diff <(strip "$work/single.json" | tr ',' '\n') <(strip "$work/run/merged.json" | tr ',' '\n') | head -n 20 >&2
    exit 1
fi
say "PASSED: the merged JSON of 4 Slurm array tasks equals the single run's bit for bit (apart from seconds); $(wc -c <"$work/run/merged.json") bytes"
