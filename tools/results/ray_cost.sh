#!/bin/sh
# tools/results/ray_cost.sh -- what a counted ray costs in time, per pass
# (docs/results/reading.md, "The balance sweep"):
#   sh tools/results/ray_cost.sh [BUILD]
#
# --balance auto prices each pass by the rays it counts (src/balance.h), so
# that its decisions are the same on every machine and thread count.  This
# measures how far that is from what the rays cost in time: for each scene,
# the hybrid at RAYCOST_SIZE^2 (256) for RAYCOST_ITERATIONS (128) with the
# paper's photons per pixel and 2 spp, and from its --stats the seconds per
# million rays of the PT pass (seconds.pt over rays.primary + rays.bounce +
# rays.shadow) and of the photon pass with its gather (seconds.photon_trace
# + seconds.gather over rays.photon_kept, the rays the balance counts; the
# photon pass also traces batches past its cut, in rays.photon), and their
# ratio: above 1, a photon ray costs more than the balance counts it;
# below 1, less.  Seconds are
# wall time on all cores (RAYCOST_THREADS, default all): run it on an idle
# machine, and read the ratio, not the seconds.
set -e
BUILD=${1:-build}
SIZE=${RAYCOST_SIZE:-256}
IT=${RAYCOST_ITERATIONS:-128}
SCENES=${RAYCOST_SCENES:-cornell ring shapes}
THREADS=${RAYCOST_THREADS:-}
W="$BUILD/raycost"
mkdir -p "$W"
get() { sed -n "s/^$1=//p" "$2"; }
dep=$(awk -v s="$SIZE" 'BEGIN { printf "%d", 50000 * s * s / (512 * 512) + 0.5 }')
emit=$(awk -v s="$SIZE" 'BEGIN { printf "%d", 400000 * s * s / (512 * 512) + 0.5 }')
printf 'Seconds per million counted rays, the hybrid at %sx%s, %s iterations, 2 spp, %s / %s photons per pass:\n\n' \
    "$SIZE" "$SIZE" "$IT" "$dep" "$emit"
printf '| scene | PT pass | photon pass + gather | photon / PT | photon rays / PT rays | photon pass share of the time |\n'
printf '|---|---|---|---|---|---|\n'
for s in $SCENES; do
    f="$W/$s.stats"
    "$BUILD/mcpm" --quiet --size "${SIZE}x$SIZE" --iterations "$IT" --photons-deposit "$dep" \
        --photons-emit "$emit" ${THREADS:+--threads "$THREADS"} --stats "$f" -o "$W/$s.pfm" "scenes/$s.scene"
    awk -v s="$s" -v tp="$(get seconds.pt "$f")" -v tph="$(get seconds.photon_trace "$f")" \
        -v tg="$(get seconds.gather "$f")" -v rp="$(get rays.primary "$f")" -v rb="$(get rays.bounce "$f")" \
        -v rs="$(get rays.shadow "$f")" -v rph="$(get rays.photon_kept "$f")" 'BEGIN {
        pt = tp / ((rp + rb + rs) / 1e6); ph = (tph + tg) / (rph / 1e6)
        printf "| %s | %.4f | %.4f | %.2f | %.2f | %.2f |\n", s, pt, ph, ph / pt, rph / (rp + rb + rs),
            (tph + tg) / (tp + tph + tg) }'
done
