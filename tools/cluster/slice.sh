#!/bin/sh
# tools/cluster/slice.sh -- render one slice of a split render into the
# shared folder; what every engine runs on each node (parallel.sh through
# GNU parallel, slice.sbatch through Slurm).
#
#   sh tools/cluster/slice.sh K N I DIR SCENE [mcpm options...]
#
# Writes DIR/slice-K.ckpt (mcpm --radius-schedule global --iterations-range
# A:B --checkpoint ...).  If that file exists -- the node was stopped, or
# the whole job is run again -- the slice resumes from it (--resume), and a
# finished slice is only rewritten, so running a job twice finishes it
# without redoing work.  MCPM names the binary (default build/mcpm
# beside this script's repository); the node needs nothing else but the
# scene and DIR.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
k=$1 n=$2 i=$3 dir=$4 scene=$5
shift 5
mcpm=${MCPM:-$here/../../build/mcpm}
range=$(sh "$here/slices.sh" "$k" "$n" "$i")
out=$dir/slice-$k.ckpt
set -- "$@" --quiet --radius-schedule global --iterations-range "$range" --checkpoint "$out"
if [ -f "$out" ]; then
    set -- "$@" --resume "$out"
fi
exec "$mcpm" "$scene" "$@"
