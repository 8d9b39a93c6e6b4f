#!/bin/sh
# tools/cluster/slices.sh -- the iteration range of slice K of N over I
# iterations, as A:B for mcpm --iterations-range: slice K covers
# [floor(K I / N), floor((K+1) I / N)), so the N slices tile 0..I-1 with
# sizes that differ by at most one.  Shared by parallel.sh and slice.sbatch.
#
#   sh tools/cluster/slices.sh K N I      prints A:B
set -eu
k=$1 n=$2 i=$3
if [ "$n" -lt 1 ] || [ "$k" -lt 0 ] || [ "$k" -ge "$n" ] || [ "$i" -lt "$n" ]; then
    echo "slices.sh: need 0 <= K < N <= I (got K=$k N=$n I=$i)" >&2
    exit 2
fi
echo "$((k * i / n)):$(((k + 1) * i / n))"
