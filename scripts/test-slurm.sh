#!/usr/bin/env bash
# Runs the sharded sweep through Slurm as a cluster would (scripts/slurm/submit.sh: an array
# of shard jobs, then a merge job with --dependency=afterok) on a one-node Slurm started
# here, on a tiny sweep, and checks the merged files against an unsharded run byte for byte.
# The sharding itself is tested without Slurm by `cargo test -p alsm-sim --test shards`.
#
# Installs slurm-wlm and munge if missing (needs root and apt-get). Skips, with exit status
# 0 and a message, when they cannot be installed or the node is not up within a minute.
# Stops only the daemons it started, by their pid files. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
skip() { echo "test-slurm: skipped: $*"; exit 0; }

[ "$(id -u)" = 0 ] || skip "installing and starting Slurm needs root"
if ! command -v sbatch >/dev/null || ! command -v slurmctld >/dev/null ||
    ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    command -v apt-get >/dev/null || skip "no apt-get to install slurm-wlm and munge"
    echo "test-slurm: installing slurm-wlm and munge"
    DEBIAN_FRONTEND=noninteractive timeout 600 apt-get install -y --no-install-recommends \
        slurm-wlm munge >/dev/null 2>&1 || skip "apt-get could not install slurm-wlm and munge"
fi

# Another Slurm on this machine would answer in place of ours.
if pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null; then
    skip "a slurmctld or slurmd already runs here"
fi

work=$(mktemp -d /tmp/alsm-slurm.XXXXXX)
started=()
# Stops the daemons started here (by their pid files, waiting until they are gone), then
# removes the scratch directory; on failure the directory and its logs are kept.
cleanup() {
    local status=$? pidfile pid
    for pidfile in "${started[@]}"; do
        [ -s "$pidfile" ] || continue
        pid=$(cat "$pidfile")
        kill "$pid" 2>/dev/null || continue
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    done
    if [ "$status" = 0 ]; then rm -rf "$work"; else echo "test-slurm: logs kept in $work" >&2; fi
}
trap cleanup EXIT

# munge: the key and the run directory, then the daemon as user munge, unless one runs.
if ! pgrep -x munged >/dev/null; then
    [ -s /etc/munge/munge.key ] || {
        mkdir -p /etc/munge
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null
    }
    chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- munged || skip "munged does not start"
    started+=(/run/munge/munged.pid)
fi

# A cluster of one node, configured in the scratch directory (SLURM_CONF points every
# client at it), so the machine's own /etc/slurm is left alone.
host=$(hostname -s)
mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<CONF
ClusterName=alsmtest
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=alsm Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
# Each daemon writes its pid file a moment after it returns: wait for it, so that the
# cleanup can find it.
pidfile_of() { for _ in $(seq 50); do [ -s "$1" ] && return 0; sleep 0.2; done; }
slurmctld -f "$SLURM_CONF" || skip "slurmctld does not start (see $work/slurmctld.log)"
started+=("$work/slurmctld.pid")
pidfile_of "$work/slurmctld.pid"
slurmd -f "$SLURM_CONF" || skip "slurmd does not start (see $work/slurmd.log)"
started+=("$work/slurmd.pid")
pidfile_of "$work/slurmd.pid"
up=0
for _ in $(seq 60); do
    if sinfo -h -N -o %t 2>/dev/null | grep -qx idle; then up=1; break; fi
    sleep 1
done
[ "$up" = 1 ] || skip "the node is not idle within a minute (see $work/*.log)"
echo "test-slurm: one-node Slurm up"

# The debug build, which `cargo test` has built already; the sweep is tiny.
cargo build -q -p alsm-sim
sim=$root/target/debug/alsm-sim
tiny=(--settings A --reps 1 --learn-secs 3 --test-secs 3 --seed 3)
"$sim" reproduce "${tiny[@]}" --threads 2 --out "$work/unsharded" >/dev/null

ids=$(ALSM_SIM=$sim SBATCH_ARGS="--chdir=$work" \
    scripts/slurm/submit.sh 3 "$work/shards" "$work/merged" "${tiny[@]}")
echo "test-slurm: $ids"
merge=${ids##* }
for _ in $(seq 300); do
    [ -z "$(squeue -h -j "$merge" 2>/dev/null)" ] && break
    sleep 1
done
[ -f "$work/merged/REPORT.md" ] || {
    cat "$work"/alsm-*.log >&2 || true
    echo "test-slurm: FAIL: the merge job wrote no REPORT.md" >&2
    exit 1
}
[ "$(ls "$work/shards")" = "$(printf 'shard-0\nshard-1\nshard-2')" ] || {
    echo "test-slurm: FAIL: expected three shard directories" >&2
    exit 1
}
diff -r "$work/unsharded" "$work/merged" >&2 || {
    echo "test-slurm: FAIL: the merged sweep differs from the unsharded one" >&2
    exit 1
}
echo "test-slurm: ok: 3 array tasks and the dependent merge gave the unsharded sweep's files"
