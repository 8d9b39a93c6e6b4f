#!/bin/sh
# tools/results/balance_sweep.sh -- --balance auto against the fixed balances
# (make balance-sweep; docs/results.md, "Balance"):
#   sh tools/results/balance_sweep.sh [BUILD]
#
# For each scene, the hybrid's relative RMSE after SWEEP_SECONDS against
# scenes/ref/SCENE.pfm (box-filtered down to SWEEP_SIZE), median over
# SWEEP_RUNS seeds, for every fixed cell of eye samples {1, 2, 4} x photon
# scale {0.5, 1, 2} (1 = the paper's photons per pixel: 12,500 stored /
# 100,000 emitted per pass at 256x256), and for --balance auto from the
# paper's default (2 spp, scale 1).  Writes a markdown page, a table per
# scene with the best fixed cell and the paper's default named and auto's
# ratio to each, to SWEEP_DOC (default docs/results/balance-sweep.md,
# replaced when the sweep is done); every run's CSV stays in
# BUILD/balance/.
#
# The full measurement is SWEEP_SIZE=256 SWEEP_SECONDS=60 SWEEP_RUNS=3
# (the default: 3 scenes x 10 balances x 3 seeds x 60 s, 90 minutes of
# both cores); a reduced one names its own size, seconds and runs.
# SWEEP_CELLS=auto reruns --balance auto alone and keeps the fixed cells
# of an earlier run in BUILD/balance/SCENE.txt (a change to the balance
# leaves a fixed balance's renders as they were: 9 minutes).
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
DOC=${SWEEP_DOC:-docs/results/balance-sweep.md}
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

commit=${RESULTS_COMMIT:-$(git describe --always --dirty 2>/dev/null || echo unknown)}
now="$(date -u '+%Y-%m-%d %H:%M UTC'), commit \`$commit\`"
if [ "${SWEEP_CELLS:-all}" = auto ]; then
    [ -f "$W/fixed-run.txt" ] || { echo "balance_sweep: no earlier run in $W (fixed-run.txt)" >&2; exit 2; }
else
    echo "$now" > "$W/fixed-run.txt"
fi
load0=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)
: > "$W/tables.md"
for scene in $SCENES; do
    if [ "${SWEEP_CELLS:-all}" = auto ]; then
        grep -v '^auto ' "$W/$scene.txt" > "$W/keep.txt" || {
            echo "balance_sweep: SWEEP_CELLS=auto needs the fixed cells of $W/$scene.txt" >&2
            exit 2
        }
        mv "$W/keep.txt" "$W/$scene.txt"
    else
        : > "$W/$scene.txt"
        for spp in 1 2 4; do
            for k in 0.5 1 2; do
                run "spp$spp-x$k" "$spp" "$k"
            done
        done
    fi
    run auto 2 1 --balance auto
    best=$(grep -v '^auto' "$W/$scene.txt" | sort -g -k2 | head -n 1)
    paper=$(grep '^spp2-x1 ' "$W/$scene.txt" | cut -d' ' -f2)
    auto=$(grep '^auto ' "$W/$scene.txt" | cut -d' ' -f2)
    {
        printf '### %s\n\n| balance | relative RMSE | iterations |\n|---|---|---|\n' "$scene"
        while read -r name err its secs; do
            tag=
            [ "$name" = "${best%% *}" ] && tag=" (best fixed)"
            [ "$name" = "spp2-x1" ] && tag="$tag (paper's default)"
            printf '| %s%s | %s | %s |\n' "$name" "$tag" "$err" "$its"
        done < "$W/$scene.txt"
        awk -v a="$auto" -v b="$(echo "$best" | cut -d' ' -f2)" -v p="$paper" 'BEGIN {
            printf "\nauto / best fixed cell: %.3f; auto / paper'"'"'s default: %.3f\n\n", a / b, a / p }'
    } >> "$W/tables.md"
done
load1=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)
{
    printf '# The balance sweep: --balance auto against fixed balances\n\n'
    printf 'Written by `make balance-sweep` (tools/results/balance_sweep.sh). '
    if [ "${SWEEP_CELLS:-all}" = auto ]; then
        printf 'Fixed cells: %s;\nauto: again, alone (`SWEEP_CELLS=auto`), %s.\n' "$(cat "$W/fixed-run.txt")" "$now"
    else
        printf '%s.\n' "$now"
    fi
    printf 'Each cell: the hybrid at %sx%s for %s s (%s clock), %s threads, median relative RMSE of %s\n' \
        "$SIZE" "$SIZE" "$T" "$CLOCK" "$THREADS" "$RUNS"
    printf 'seeds (3000-) against scenes/ref/SCENE.pfm; sppK-xS: K eye samples per pixel, S times the\n'
    printf "paper's photons per pixel (%s stored / %s emitted per pass at this size); auto starts from\n" \
        "$(awk -v b="$base" 'BEGIN { printf "%d", 50000 * b }')" "$(awk -v b="$base" 'BEGIN { printf "%d", 400000 * b }')"
    printf "the paper's default, spp2-x1. Load average before: %s; after: %s.\n\n" "$load0" "$load1"
    cat "$W/tables.md"
} > "$DOC.tmp"
mv "$DOC.tmp" "$DOC"
echo "balance_sweep: wrote $DOC"
