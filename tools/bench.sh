#!/bin/sh
# tools/bench.sh -- `make bench [OBJ=mesh.obj] [SECONDS=10] [RUNS=3] [SIZE=128x128]`
#
# 1. Ray throughput (build/raybench): primary, diffuse-bounce and shadow rays,
#    one thread and all threads, on scenes/cornell.scene and on OBJ if given.
# 2. What accuracy costs in time (build/convergence): RMSE against a long PT
#    reference at equal wall time for pt, hybrid and sppm on the paper's three
#    scenes, medians over RUNS runs (paper Fig. 3).
# 3. The paper's Tables 1 and 2 from --stats (tools/tables.sh, TABLE_SECONDS each).
# Numbers are for this machine at this moment: compare ratios from one run,
# never absolute times from different runs (docs/performance.md).
set -e
BUILD=${1:-build}
OBJ=${2:-}
SECONDS_PER=${SECONDS:-10}
RUNS=${RUNS:-3}
SIZE=${SIZE:-128x128}

echo "== ray throughput"
if [ -n "$OBJ" ]; then
    "$BUILD/raybench" scenes/cornell.scene "$OBJ"
else
    "$BUILD/raybench" scenes/cornell.scene
fi

for s in cornell ring shapes; do
    echo
    echo "== accuracy vs time: scenes/$s.scene ($SIZE, $SECONDS_PER s, median of $RUNS runs)"
    "$BUILD/convergence" --size "$SIZE" --seconds "$SECONDS_PER" --runs "$RUNS" "scenes/$s.scene"
done

echo
echo "== the paper's Tables 1 and 2 (equal time, ${TABLE_SECONDS:-20} s per run, 512x512)"
sh tools/tables.sh "$BUILD" "${TABLE_SECONDS:-20}" 512x512
