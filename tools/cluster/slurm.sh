#!/bin/sh
# tools/cluster/slurm.sh -- split one render into N slices as a Slurm job
# array (slice.sbatch, one task per slice) and a merge job that runs when
# every task succeeded (merge.sbatch, --dependency=afterok) (docs/farm.md).
#
#   sh tools/cluster/slurm.sh [-v VAR] [-- SBATCH_OPTIONS...] N ITERATIONS DIR OUT SCENE [mcpm options...]
#
#   N, ITERATIONS, DIR, OUT, SCENE, -v as in parallel.sh; DIR, OUT, SCENE
#   and the binaries must be on a file system every node mounts (absolute
#   paths are safest).
#   SBATCH_OPTIONS  passed to both sbatch calls, up to a lone "--", e.g.
#                   "-p long --time=08:00:00 --cpus-per-task=32 --"
#                   (give mcpm --threads to match --cpus-per-task)
# Environment: MCPM, MERGE (default build/mcpm, build/merge, made absolute).
# Prints "ARRAY_JOB_ID MERGE_JOB_ID".  A requeued or failed task resumes
# from its slice file when run again (slice.sh), so `scontrol requeue` or
# resubmitting the same command finishes an interrupted render.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
var=""
sb=""
if [ "${1:-}" = -v ]; then var=$2; shift 2; fi
if [ "${1:-}" = -- ]; then
    shift
    while [ $# -gt 0 ] && [ "$1" != -- ]; do sb="$sb $1"; shift; done
    [ $# -gt 0 ] && shift
fi
if [ $# -lt 5 ]; then
    sed -n '2,20p' "$0" >&2
    exit 2
fi
abs() { case $1 in /*) echo "$1" ;; *) echo "$(pwd)/$1" ;; esac; }
FARM_N=$1 FARM_ITER=$2
FARM_DIR=$(abs "$3") FARM_OUT=$(abs "$4") FARM_SCENE=$(abs "$5")
shift 5
FARM_OPTS="$*"
FARM_MERGE_OPTS=""
if [ -n "$var" ]; then
    FARM_OPTS="$FARM_OPTS --variance pfm:/dev/null"
    FARM_MERGE_OPTS="--variance $(abs "$var")"
fi
FARM_TOOLS=$here
MCPM=$(abs "${MCPM:-$here/../../build/mcpm}")
MERGE=$(abs "${MERGE:-$here/../../build/merge}")
export FARM_N FARM_ITER FARM_DIR FARM_OUT FARM_SCENE FARM_OPTS FARM_MERGE_OPTS FARM_TOOLS MCPM MERGE
mkdir -p "$FARM_DIR"
sh "$here/slices.sh" 0 "$FARM_N" "$FARM_ITER" >/dev/null
# shellcheck disable=SC2086 # $sb is a list of sbatch options
arr=$(sbatch --parsable $sb --chdir="$FARM_DIR" --array=0-$((FARM_N - 1)) "$here/slice.sbatch")
arr=${arr%%;*}
# shellcheck disable=SC2086
mrg=$(sbatch --parsable $sb --chdir="$FARM_DIR" --dependency=afterok:"$arr" "$here/merge.sbatch")
echo "$arr ${mrg%%;*}"
