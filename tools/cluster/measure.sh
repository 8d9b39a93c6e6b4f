#!/bin/sh
# tools/cluster/measure.sh -- the figures of docs/farm.md: checkpoint
# sizes, merge times against slice count and image size, a slice's fixed
# and per-iteration seconds (for the strong-scaling estimate), and the
# relative RMSE of the global radius schedule against the progressive one
# at equal time on the paper's scenes.  Long: run it with nice.
#
#   nice sh tools/cluster/measure.sh [ITERATIONS] [SEEDS] [rmse]
#
# A third argument `rmse` runs the last part only.
# ITERATIONS per render in the RMSE part (default 24), SEEDS seeds per
# schedule and scene (default 2).  Times are CPU seconds (user + system,
# /usr/bin/time), which a machine shared with other work does not inflate
# the way it does wall time; the RMSE is compared at equal iterations,
# whose CPU seconds are printed beside it (equal time = equal iterations
# when the two schedules cost the same per iteration).  Scratch in
# build/measure.
set -eu
cd "$(dirname "$0")/../.."
iters=${1:-24}
seeds=${2:-2}
only=${3:-}
b=build
w=$b/measure
rm -rf "$w"
mkdir -p "$w"
# cpu CMD...: run it, print its user + system seconds
cpu() {
    /usr/bin/time -f '%U %S' -o "$w/time" "$@" || exit 1
    awk '{ printf "%.3f", $1 + $2 }' "$w/time"
}
paper="--photons-deposit 12500 --photons-emit 100000"

if [ "$only" != rmse ]; then
echo "== checkpoint bytes per megapixel (256x256, 1 iteration, cornell)"
for c in "hybrid:" "hybrid:--variance $w/v.pfm" "hybrid:--aov $w/a.pfm=caustic" "pt:" \
    "sppm:--radius-schedule global --variance $w/v.pfm"; do
    algo=${c%%:*} extra=${c#*:}
    # shellcheck disable=SC2086
    $b/mcpm scenes/cornell.scene --quiet --size 256x256 --algo "$algo" --iterations 1 $paper \
        -o "$w/x.pfm" --checkpoint "$w/s.ckpt" $extra
    bytes=$(wc -c <"$w/s.ckpt")
    echo "$algo $extra: $bytes bytes, $(echo "$bytes / 65536 * 1000000 / 1000000" | bc -l | cut -c1-6) MB per megapixel" | sed "s|$w/||g"
done

echo "== merge seconds against slices and image size (hybrid --variance, 1 iteration a slice)"
for size in 128 256 512; do
    k=0
    while [ $k -lt 32 ]; do
        $b/mcpm scenes/cornell.scene --quiet --size ${size}x$size --spp 1 --photons-deposit 2000 \
            --photons-emit 20000 --radius-schedule global --variance pfm:/dev/null \
            --iterations-range $k:$((k + 1)) --checkpoint "$w/m$size-$k.ckpt"
        k=$((k + 1))
    done
    for n in 2 8 32; do
        set --
        k=0
        while [ $k -lt $n ]; do set -- "$@" "$w/m$size-$k.ckpt"; k=$((k + 1)); done
        echo "${size}x$size, $n slices: $(cpu $b/merge -o "$w/m.pfm" --variance "$w/mv.pfm" "$@") s"
    done
done

echo "== one slice's seconds: fixed part and per iteration (256x256, paper photons, --threads 2)"
for scene in cornell ring glass_point; do
    for it in 1 9; do
        # shellcheck disable=SC2086
        eval "t$it=$(cpu $b/mcpm scenes/$scene.scene --quiet --size 256x256 $paper --threads 2 \
            --radius-schedule global --iterations-range 0:$it --checkpoint "$w/t.ckpt")"
    done
    # shellcheck disable=SC2154 # t1 t9 set by eval
    echo "$scene: 1 iteration $(echo "$t1" | cut -c1-6) s, 9 iterations $(echo "$t9" | cut -c1-6) s; per iteration $(echo "($t9 - $t1) / 8" | bc -l | cut -c1-6) s, fixed $(echo "$t1 - ($t9 - $t1) / 8" | bc -l | cut -c1-6) s"
done

fi

echo "== relative RMSE against scenes/ref after $iters iterations (hybrid, 256x256, paper photons, --threads 2)"
for scene in ${MEASURE_SCENES:-cornell ring shapes glass_point}; do
    for sched in progressive global; do
        s=1
        while [ $s -le "$seeds" ]; do
            # shellcheck disable=SC2086
            t=$(cpu $b/mcpm scenes/$scene.scene --quiet --size 256x256 $paper --threads 2 \
                --seed $((40 + s)) --radius-schedule $sched --iterations "$iters" -o "$w/r.pfm")
            rel=$($b/rmse "$w/r.pfm" scenes/ref/$scene.pfm | sed -n 's/^rel_rmse=//p')
            echo "$scene $sched seed $((40 + s)): rel_rmse=$rel, $t CPU s"
            s=$((s + 1))
        done
    done
done
