#!/bin/sh
# tools/cluster/parallel.sh -- split one render into N independent slices,
# run them with GNU parallel (local cores, or other machines with
# --sshlogin), and merge them (docs/farm.md).
#
#   sh tools/cluster/parallel.sh [-j JOBS] [-S SSHLOGINS] N ITERATIONS DIR OUT SCENE [mcpm options...]
#
#   N           slices (each one process: mcpm --iterations-range A:B)
#   ITERATIONS  iterations of the whole render
#   DIR         a folder every machine sees (slice-K.ckpt files go there)
#   OUT         the merged image (build/merge -o OUT); OUT.stats beside it
#   -j JOBS     slices at a time per machine (parallel's -j; default 1, so
#               each slice may use all the machine's cores with --threads)
#   -v VAR      also the merged variance (the slices keep the error-bar
#               sums: --variance pfm:/dev/null; the merge writes VAR)
#   -S LOGINS   parallel's --sshlogin list, e.g. ":,node2,4/node3" (":" is
#               this machine); each needs mcpm at the same path, the scene
#               and DIR at the same paths
# Environment: MCPM, MERGE (the binaries; default build/mcpm, build/merge).
# A slice that fails is retried once; run the script again after a crash
# and finished slices are kept, stopped ones resumed (slice.sh).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
jobs=1
logins=""
var=""
while [ $# -gt 0 ]; do
    case $1 in
    -j) jobs=$2; shift 2 ;;
    -S) logins=$2; shift 2 ;;
    -v) var=$2; shift 2 ;;
    *) break ;;
    esac
done
if [ $# -lt 5 ]; then
    sed -n '2,20p' "$0" >&2
    exit 2
fi
n=$1 iters=$2 dir=$3 out=$4 scene=$5
shift 5
[ -n "$var" ] && set -- "$@" --variance pfm:/dev/null
merge=${MERGE:-$here/../../build/merge}
command -v parallel >/dev/null || { echo "parallel.sh: GNU parallel is not installed" >&2; exit 2; }
mkdir -p "$dir"
k=0
ks=""
while [ $k -lt "$n" ]; do ks="$ks $k"; k=$((k + 1)); done
# shellcheck disable=SC2086 # $ks is a list
if [ -n "$logins" ]; then
    parallel --will-cite --halt now,fail=1 --retries 2 -j "$jobs" -S "$logins" \
        sh "$here/slice.sh" {} "$n" "$iters" "$dir" "$scene" "$@" ::: $ks
else
    parallel --will-cite --halt now,fail=1 --retries 2 -j "$jobs" \
        sh "$here/slice.sh" {} "$n" "$iters" "$dir" "$scene" "$@" ::: $ks
fi
set --
[ -n "$var" ] && set -- --variance "$var"
k=0
while [ $k -lt "$n" ]; do set -- "$@" "$dir/slice-$k.ckpt"; k=$((k + 1)); done
exec "$merge" -o "$out" --stats "$out.stats" "$@"
