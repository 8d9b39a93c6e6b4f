#!/bin/sh
# tools/results/results.sh -- docs/results.md and docs/results/ (make results):
#   sh tools/results/results.sh [BUILD]
#
# For each paper scene at 256x256, against its committed reference in
# scenes/ref/ (tools/results/refs.sh, made only if missing, or again with
# RESULTS_REFS=rebuild):
#   1. build/convergence runs pt, sppm, the hybrid and the hybrid under
#      --balance auto (`auto`) RESULTS_RUNS times (different seeds) for
#      RESULTS_SECONDS each, from the paper's photons per pixel, and appends
#      the relative RMSE at checkpoints to docs/results/SCENE.csv;
#   2. build/plot curves draws docs/results/SCENE.svg (the paper's Fig. 3)
#      and adds the scene's rows to the slope, time-to-target and
#      equal-time tables;
#   3. build/pictures images writes the equal-time crops and error maps (PNG);
#   4. the balance sweep runs the hybrid once per (spp, photons) pair, and
#      once under --balance auto, for RESULTS_SWEEP_SECONDS.
# RESULTS_QUICK=1 shortens every run (6 s runs, 3 s sweep): a few minutes,
# to check the pipeline; its numbers are labelled as such.
# RESULTS_ALGOS=auto runs only what --balance auto renders (its seeds in
# step 1, its sweep cell in step 4: 10 minutes) after a change to the
# balance, which leaves the fixed balance's renders as they were: the
# other algorithms' rows of docs/results/SCENE.csv, their images and
# sweep cells are kept from the run that docs/results.md names, and the
# page says which runs are from when.
set -e
BUILD=${1:-build}
QUICK=${RESULTS_QUICK:-}
ONLY=${RESULTS_ALGOS:-all}
case $ONLY in all | auto) ;; *) echo "results: RESULTS_ALGOS is all or auto" >&2; exit 2 ;; esac
if [ -n "$QUICK" ]; then
    T=${RESULTS_SECONDS:-6}
    SWEEP_T=${RESULTS_SWEEP_SECONDS:-3}
    NCK=7
else
    T=${RESULTS_SECONDS:-60}
    SWEEP_T=${RESULTS_SWEEP_SECONDS:-20}
    NCK=10
fi
RUNS=${RESULTS_RUNS:-3}
SCENES=${RESULTS_SCENES:-cornell ring shapes}
DOC=${RESULTS_DOC:-docs/results.md}
OUT=${RESULTS_DIR:-docs/results}
SIZE=256x256
# Photons per pass relative to the paper's 50,000 / 400,000 at 512x512:
# 0.25 is the paper's photons per pixel at 256x256.
PSCALE=0.25
SWEEP_SPP="1 2 4"
SWEEP_PSCALE="0.125 0.25 0.5"
W="$BUILD/results"
mkdir -p "$W" "$OUT"

get() { sed -n "s/^$1=//p" "$2"; }
say() { printf 'results: %s\n' "$*" >&2; }

# The crop rectangles (x,y,w,h at 256x256).  The caustic one is the 48x48
# window holding the most caustic light (an --aov caustic render), the
# other a bright window with little of it (cornell 7 %, ring 3 %, shapes
# 1.4 % of its light is caustic).
rects() {
    case $1 in
    cornell) echo "caustic=156,204,48,48 noncaustic=60,120,48,48" ;;
    ring) echo "caustic=104,124,48,48 noncaustic=108,0,48,48" ;;
    shapes) echo "caustic=108,80,48,48 noncaustic=150,200,48,48" ;;
    *) echo "all=0,0,48,48" ;;
    esac
}

references() {
    missing=
    for s in $SCENES; do
        [ -f "scenes/ref/$s.pfm" ] && [ -f "scenes/ref/$s.txt" ] || missing="$missing $s"
    done
    if [ "${RESULTS_REFS:-}" = rebuild ]; then
        say "rebuilding the references (tools/results/refs.sh)"
        REFS_FORCE=1 REFS_SCENES="$SCENES" sh tools/results/refs.sh "$BUILD"
    elif [ -n "$missing" ]; then
        say "making the missing references:$missing"
        REFS_SCENES="$missing" sh tools/results/refs.sh "$BUILD"
    fi
}

# curves SCENE: the equal-time runs, then the plot and the table rows.
curves() {
    floor=$(get ref.noise_rel_rmse "scenes/ref/$1.txt")
    # The bias the reference may share with the hybrid (its tiles taken
    # from the hybrid), at two standard errors (tools/results/refcombine.c).
    bias=$(get ref.shared_bias_upper "scenes/ref/$1.txt")
    if [ -z "$floor" ] || [ -z "$bias" ]; then
        say "scenes/ref/$1.txt lacks ref.noise_rel_rmse or ref.shared_bias_upper: run tools/results/refs.sh" \
            "(a reference without PT halves, glass_point's, cannot bound its bias)"
        exit 1
    fi
    if [ "$ONLY" = auto ]; then
        say "$1: auto x $RUNS seeds x $T s (the other rows of $OUT/$1.csv kept)"
        rm -f "$W/$1-auto.csv"
        "$BUILD/convergence" --size $SIZE --seconds "$T" --runs "$RUNS" --checkpoints $NCK \
            --photon-scale $PSCALE --ref "scenes/ref/$1.pfm" --csv "$W/$1-auto.csv" \
            --save "$W/$1" --algos auto "scenes/$1.scene" > "$W/$1-convergence-auto.txt"
        grep -v "^$1.scene,auto," "$OUT/$1.csv" > "$W/$1-keep.csv"
        grep "^$1.scene,auto," "$W/$1-auto.csv" >> "$W/$1-keep.csv"
        mv "$W/$1-keep.csv" "$OUT/$1.csv"
    else
        rm -f "$OUT/$1.csv"
        say "$1: pt, sppm, hybrid, auto x $RUNS seeds x $T s"
        "$BUILD/convergence" --size $SIZE --seconds "$T" --runs "$RUNS" --checkpoints $NCK \
            --photon-scale $PSCALE --ref "scenes/ref/$1.pfm" --csv "$OUT/$1.csv" \
            --save "$W/$1" --algos pt,sppm,hybrid,auto "scenes/$1.scene" > "$W/$1-convergence.txt"
    fi
    "$BUILD/plot" curves "$OUT/$1.csv" --scene "$1" --floor "$floor" --bias "$bias" --svg "$OUT/$1.svg" \
        --slopes "$W/slopes.md" --ttt "$W/ttt.md" --final "$W/final.md"
}

# pictures SCENE: crops and error maps of the equal-time images.
pictures() {
    args=
    for r in $(rects "$1"); do args="$args --rect $r"; done
    # shellcheck disable=SC2086
    "$BUILD/pictures" images --ref "scenes/ref/$1.pfm" --dir "$OUT" --name "$1" $args \
        pt="$W/$1-pt.pfm" sppm="$W/$1-sppm.pfm" hybrid="$W/$1-hybrid.pfm" > "$W/$1-regions.md"
}

# sweep_cell SCENE SPP PSCALE ALGO: one run of SWEEP_T seconds, a line of
# BUILD/results/SCENE-sweep.txt (ALGO auto: --balance auto from that cell).
sweep_cell() {
    c="$W/sweep-$1-$2-$3-$4.csv"
    rm -f "$c"
    "$BUILD/convergence" --size $SIZE --seconds "$SWEEP_T" --runs 1 --checkpoints 4 \
        --spp "$2" --photon-scale "$3" --ref "scenes/ref/$1.pfm" --csv "$c" \
        --algos "$4" --seed-base 2000 "scenes/$1.scene" > /dev/null
    "$BUILD/plot" final "$c" --algo "$4" > "$W/f.txt"
    printf '%s %s %s %s %s %s\n' "$2" "$3" "$(get rel_rmse "$W/f.txt")" \
        "$(get iterations "$W/f.txt")" "$(get seconds "$W/f.txt")" "$4" >> "$W/$1-sweep.txt"
}

# sweep SCENE: the hybrid's error after SWEEP_T seconds for each balance,
# then --balance auto starting from the paper's (2 spp, PSCALE).
sweep() {
    if [ "$ONLY" = auto ]; then
        grep -v ' auto$' "$W/$1-sweep.txt" > "$W/$1-sweep-keep.txt"
        mv "$W/$1-sweep-keep.txt" "$W/$1-sweep.txt"
    else
        : > "$W/$1-sweep.txt"
        for k in $SWEEP_SPP; do
            for p in $SWEEP_PSCALE; do
                sweep_cell "$1" "$k" "$p" hybrid
            done
        done
    fi
    sweep_cell "$1" 2 "$PSCALE" auto
}

# The CPU the runs got: the children's user + system seconds (the shell's
# `times`, in BUILD/results/times.txt) over wall seconds x cores.  1 means
# they had the machine.
cpu_share() {
    wall=$(($(date +%s) - $1))
    n=$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1)
    sed -n 2p "$W/times.txt" | awk -v w="$wall" -v n="$n" '{
        c = 0
        for (i = 1; i <= 2; i++) { split($i, a, "m"); c += a[1] * 60 + a[2] }
        printf "%.2f (%.0f CPU s in %d wall s on %d cores)", (w > 0 ? c / (w * n) : 0), c, w, n }'
}

main() {
    references
    rm -f "$W/slopes.md" "$W/ttt.md" "$W/final.md"
    start=$(date -u '+%Y-%m-%d %H:%M UTC')
    t0=$(date +%s)
    load0=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)
    if [ "$ONLY" = auto ]; then
        # the run the page names: its date and commit (results_doc.sh)
        RESULTS_BASE=$(sed -n 's/^Written by `make results` (tools\/results\/results.sh) on \(.*\), commit `\([^`]*\)`.*/\1, commit `\2`/p' \
            "$DOC" | head -n 1)
        [ -n "$RESULTS_BASE" ] || { say "RESULTS_ALGOS=auto: $DOC names no earlier run"; exit 1; }
        export RESULTS_BASE
    fi
    for s in $SCENES; do
        curves "$s"
        [ "$ONLY" = auto ] || pictures "$s"
        say "$s: balance sweep, 10 x $SWEEP_T s"
        sweep "$s"
    done
    "$BUILD/pictures" colorbar "$OUT/colorbar.svg"
    load1=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)
    times > "$W/times.txt" # here, not in $(...): a subshell has no children yet
    share=$(cpu_share "$t0")
    sh tools/results/results_doc.sh "$BUILD" "$start" "$load0" "$load1" "$share" > "$DOC.tmp"
    mv "$DOC.tmp" "$DOC"
    say "wrote $DOC and $OUT/"
}

export BUILD T SWEEP_T RUNS SCENES OUT SIZE PSCALE SWEEP_SPP SWEEP_PSCALE QUICK NCK
main
