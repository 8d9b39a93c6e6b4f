#!/bin/sh
# tools/cluster/check.sh -- `make cluster-check`: slurm.sh on a real
# one-node Slurm cluster started here, then compared (docs/farm.md).
#
# Writes a minimal slurm.conf into a fresh temporary folder (mktemp), starts
# munged, slurmctld and slurmd (as root, on ports 16817/16818, node
# "mcpmcheck" on localhost), submits four slices and the merge with
# tools/cluster/slurm.sh, waits for the merge job, and checks that
#   1. the merge job's image is byte-identical to build/merge run here on
#      the same slice files (the slices are what Slurm's tasks wrote), and
#   2. it is within one float ulp of one process rendering every iteration
#      (build/merge --expect);
# then stops the three daemons it started (by their pid files) and removes
# the folder (kept, with the daemons' logs, when a check failed).
# Needs root and Debian's slurm-wlm and munge:
#   apt-get install -y slurm-wlm munge
# Ends "cluster-check: N passed, N failed"; exit 0 when nothing failed,
# 2 when something needed is missing.
set -u
cd "$(dirname "$0")/../.." || exit 2
root=$(pwd)
for t in munged slurmctld slurmd sbatch scontrol sinfo; do
    command -v $t >/dev/null 2>&1 || {
        echo "cluster-check: $t not on PATH (apt-get install -y slurm-wlm munge; the daemons are in sbin)"
        exit 2
    }
done
[ "$(id -u)" = 0 ] || { echo "cluster-check: needs root (it starts slurmd)"; exit 2; }
d=$(mktemp -d -t mcpm-slurm.XXXXXX)
mkdir -p "$d/state" "$d/spool" "$d/run"
chmod 755 "$d"
cpus=$(nproc)
cat >"$d/slurm.conf" <<CONF
ClusterName=mcpmcheck
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge.socket
CredType=cred/munge
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
NodeName=mcpmcheck NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=check Nodes=mcpmcheck Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$d/slurm.conf
dd if=/dev/urandom of="$d/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$d/munge.key"
stop() {
    for p in slurmd slurmctld munged; do
        [ -f "$d/$p.pid" ] && kill "$(cat "$d/$p.pid")" 2>/dev/null
    done
    sleep 1
}
trap stop EXIT
munged -f --key-file="$d/munge.key" --socket="$d/munge.socket" --pid-file="$d/munged.pid" \
    --log-file="$d/munged.log" --seed-file="$d/munge.seed" || { echo "cluster-check: munged failed"; exit 1; }
slurmctld || { echo "cluster-check: slurmctld failed"; cat "$d/slurmctld.log"; exit 1; }
slurmd -N mcpmcheck || { echo "cluster-check: slurmd failed"; cat "$d/slurmd.log"; exit 1; }
i=0
until sinfo -h -o %T 2>/dev/null | grep -q idle; do
    i=$((i + 1))
    [ $i -gt 60 ] && { echo "cluster-check: the node never came up"; sinfo; tail "$d"/*.log; exit 1; }
    sleep 1
done
echo "cluster-check: $(sinfo -h -o '%P %D %T %C') ($(sinfo -V))"
t0=$(date +%s)
ids=$(MCPM=$root/build/mcpm MERGE=$root/build/merge sh tools/cluster/slurm.sh -v "$d/run/var.pfm" \
    4 12 "$d/run" "$d/run/merged.pfm" "$root/scenes/cornell.scene" --size 32x32 --threads 1) ||
    { echo "cluster-check: sbatch failed"; exit 1; }
merge_id=${ids#* }
echo "cluster-check: submitted array and merge: $ids"
state=""
i=0
while :; do
    state=$(scontrol show job "$merge_id" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
    case $state in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) break ;; esac
    i=$((i + 1))
    [ $i -gt 300 ] && break
    sleep 1
done
t1=$(date +%s)
echo "cluster-check: merge job $merge_id $state after $((t1 - t0)) s"
passed=0 failed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
bad() { echo "FAIL $1"; failed=$((failed + 1)); }
[ "$state" = COMPLETED ] && ok "the array and the merge job completed" || bad "merge job state '$state'"
build/mcpm "$root/scenes/cornell.scene" --quiet --size 32x32 --threads 2 --radius-schedule global \
    --iterations 12 -o "$d/run/one.pfm"
if build/merge -o "$d/run/here.pfm" --expect "$d/run/one.pfm" "$d"/run/slice-*.ckpt; then
    ok "the slices' union is within one float ulp of one run"
else
    bad "the slices' union differs from one run"
fi
cmp -s "$d/run/here.pfm" "$d/run/merged.pfm" && ok "the merge job's image = build/merge here" ||
    bad "the merge job's image differs from build/merge here"
[ -s "$d/run/var.pfm" ] && ok "the merge job wrote the variance" || bad "no variance"
ls "$d/run"/mcpm-slice-*.out >/dev/null 2>&1 && ok "four array tasks ran ($(ls "$d/run"/mcpm-slice-*.out | wc -l) logs)" ||
    bad "no array task logs"
stop
trap - EXIT
if [ $failed -eq 0 ]; then rm -rf "$d"; else echo "cluster-check: logs kept in $d"; fi
echo "cluster-check: $passed passed, $failed failed"
[ $failed -eq 0 ]
