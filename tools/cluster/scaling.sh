#!/bin/sh
# tools/cluster/scaling.sh -- the strong-scaling estimate of docs/farm.md
# from measured figures (tools/cluster/measure.sh) and stated assumptions:
#
#   sh tools/cluster/scaling.sh ITERS ITER_CPU FIXED_CPU THREADS MERGE0 MERGE1 SLICE_MB BW_MBS WAVE_S
#
#   ITERS      iterations of the whole render
#   ITER_CPU   CPU seconds per iteration; a node runs it on THREADS cores
#              (wall = ITER_CPU / THREADS, the pass scaling taken as perfect)
#   FIXED_CPU  a slice's fixed CPU seconds (scene, BVH, pilot, its file)
#   MERGE0 MERGE1  merge CPU seconds = MERGE0 + MERGE1 x slices
#   SLICE_MB   one slice file, MB; BW_MBS the shared folder's MB/s
#   WAVE_S     the engine's latency to start one wave of jobs (assumed)
#
# Wall time on N nodes, one slice each:
#   slices  FIXED/THREADS + ceil(ITERS/N) ITER_CPU/THREADS + WAVE
#   flat    + WAVE + merge(N) + N SLICE_MB / BW        (one merge job)
#   tree    + levels x (WAVE + merge(8) + 8 SLICE_MB / BW), merging 8 at a
#             time, each level's merges in parallel on their own nodes
set -eu
[ $# -eq 9 ] || { sed -n '2,20p' "$0" >&2; exit 2; }
awk -v I="$1" -v t="$2" -v f="$3" -v th="$4" -v m0="$5" -v m1="$6" -v s="$7" -v bw="$8" -v wv="$9" 'BEGIN {
    printf "| nodes | iterations a slice | slices (s) | flat merge (s) | wall, flat (s) | speed-up | tree merge (s) | wall, tree (s) | speed-up |\n"
    printf "|---|---|---|---|---|---|---|---|---|\n"
    n1 = 0
    for (k = 0; k < 4; k++) {
        N = (k == 0 ? 1 : k == 1 ? 8 : k == 2 ? 64 : 512)
        per = int((I + N - 1) / N)
        sl = f / th + per * t / th + wv
        flat = (N > 1 ? wv + m0 + m1 * N + N * s / bw : 0)
        lev = 0; for (x = N; x > 1; x = int((x + 7) / 8)) lev++
        tree = lev * (wv + m0 + m1 * 8 + 8 * s / bw)
        if (N == 1) { base = sl }
        printf "| %d | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n", N, per, sl, flat, sl + flat, base / (sl + flat), tree, sl + tree, base / (sl + tree)
    }
}'
