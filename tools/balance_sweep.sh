#!/bin/sh
# tools/balance_sweep.sh -- --balance auto against the fixed balances
# (make balance-sweep; docs/results.md, "Balance"):
#   sh tools/balance_sweep.sh [BUILD]
#
# For each scene, the hybrid's relative RMSE after SWEEP_SECONDS against
# scenes/ref/SCENE.pfm (box-filtered down to SWEEP_SIZE), median over
# SWEEP_RUNS seeds, for every fixed cell of eye samples {1, 2, 4} x photon
# scale {0.5, 1, 2} (1 = the paper's photons per pixel: 12,500 stored /
# 100,000 emitted per pass at 256x256), and for --balance auto from the
# paper's default (2 spp, scale 1).  Prints a markdown table per scene,
# with the best fixed cell and the paper's default named, to stdout;
# every run's CSV stays in BUILD/balance/.
#
# The full measurement is SWEEP_SIZE=256 SWEEP_SECONDS=60 SWEEP_RUNS=3
# (the default: 3 scenes x 10 balances x 3 seeds x 60 s, 90 minutes of
# both cores); a reduced one names its own size, seconds and runs.
set -e
BUILD=${1:-build}
SIZE=${SWEEP_SIZE:-256}
T=${SWEEP_SECONDS:-60}
RUNS=${SWEEP_RUNS:-3}
SCENES=${SWEEP_SCENES:-cornell ring shapes}
THREADS=${SWEEP_THREADS:-2}
# SWEEP_CLOCK=cpu: SWEEP_SECONDS of CPU (all threads), for a shared machine
CLOCK=${SWEEP_CLOCK:-wall}
W="$BUILD/balance"
mkdir -p "$W"
# the paper's photons per pixel at SIZE: 50,000 / 400,000 at 512x512
base=$(awk -v s="$SIZE" 'BEGIN { printf "%.6g", s * s / (512 * 512) }')

get() { sed -n "s/^$1=//p" "$2"; }

# run NAME SPP SCALE [--balance auto]: one cell, its median into $W/NAME.txt
run() {
    name=$1 spp=$2 k=$3
    shift 3
    c="$W/$scene-$name.csv"
    rm -f "$c"
    ps=$(awk -v b="$base" -v k="$k" 'BEGIN { printf "%.6g", b * k }')
    "$BUILD/convergence" --size "${SIZE}x$SIZE" --seconds "$T" --runs "$RUNS" --checkpoints 4 \
        --threads "$THREADS" --spp "$spp" --photon-scale "$ps" --ref "scenes/ref/$scene.pfm" \
        --csv "$c" --algos hybrid --seed-base 3000 --clock "$CLOCK" "$@" "scenes/$scene.scene" > /dev/null
    "$BUILD/plot" final "$c" --algo hybrid > "$W/f.txt"
    printf '%s %s %s %s\n' "$name" "$(get rel_rmse "$W/f.txt")" "$(get iterations "$W/f.txt")" \
        "$(get seconds "$W/f.txt")" >> "$W/$scene.txt"
}

printf 'Balance sweep: %sx%s, %s s (%s clock) per run, median of %s seeds (3000-), %s threads, hybrid;\n' \
    "$SIZE" "$SIZE" "$T" "$CLOCK" "$RUNS" "$THREADS"
printf 'load average before: %s\n\n' "$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)"
for scene in $SCENES; do
    : > "$W/$scene.txt"
    for spp in 1 2 4; do
        for k in 0.5 1 2; do
            run "spp$spp-x$k" "$spp" "$k"
        done
    done
    run auto 2 1 --balance auto
    best=$(grep -v '^auto' "$W/$scene.txt" | sort -g -k2 | head -n 1)
    printf '### %s\n\n| balance | relative RMSE | iterations |\n|---|---|---|\n' "$scene"
    while read -r name err its secs; do
        tag=
        [ "$name" = "${best%% *}" ] && tag=" (best fixed)"
        [ "$name" = "spp2-x1" ] && tag="$tag (paper's default)"
        printf '| %s%s | %s | %s |\n' "$name" "$tag" "$err" "$its"
    done < "$W/$scene.txt"
    printf '\n'
done
printf 'load average after: %s\n' "$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)"
