#!/bin/sh
# tools/bench/bench.sh -- `make bench [OBJ=mesh.obj] [SECONDS=10] [RUNS=3] [SIZE=128x128]
#                   [BENCH_QUICK=1] [BENCH_SIZE=512x512] [BENCH_ITERATIONS=8]`
#
# 1. Ray throughput (build/raybench): primary, diffuse-bounce and shadow rays,
#    one thread and BENCH_THREADS (2), on scenes/cornell.scene and on OBJ.
# 2. Seconds per stage (PT, photon trace, gather with its kd-tree build,
#    reconstruct) at 1 and at BENCH_THREADS threads for pt, hybrid and sppm
#    on the paper's three scenes: BENCH_ITERATIONS iterations at BENCH_SIZE,
#    the two thread counts run back to back with the same seed (the same
#    work: images are bit-identical for any --threads), RUNS pairs;
#    BENCH_MIN_CPU=0.9 counts a pair only if both runs got 90% of their
#    cores (at most 3 x RUNS pairs tried; raybench gets --min-cpu 90).
# 3. What accuracy costs in time (build/convergence): RMSE against a long PT
#    reference at equal wall time, medians over RUNS runs (paper Fig. 3).
# 4. The paper's Tables 1 and 2 from --stats (tools/results/tables.sh, TABLE_SECONDS each).
#
# Steps 1-3 also go to BENCH_OUT (default BUILD/bench.txt), one figure a line,
# `key=median min max` over the runs, for tools/bench/bench_compare
# (docs/performance.md, "make bench: build/bench.txt").  BENCH_QUICK=1 (about
# a minute): 64k rays, 128x128 with 3 iterations, no steps 3 and 4.
# BENCH_KEEP=1 keeps the scratch folder (every run's --stats) in TMPDIR.
# Numbers are for this machine at this moment: compare ratios from one run,
# never absolute times from different runs (docs/performance.md).
set -e
BUILD=${1:-build}
OBJ=${2:-}
SECONDS_PER=${SECONDS:-10}
RUNS=${RUNS:-3}
SIZE=${SIZE:-128x128}
QUICK=${BENCH_QUICK:-0}
THREADS=${BENCH_THREADS:-2}
MIN_CPU=${BENCH_MIN_CPU:-0}
OUT=${BENCH_OUT:-$BUILD/bench.txt}
if [ "$QUICK" = 1 ]; then
    STAGE_SIZE=${BENCH_SIZE:-128x128}
    STAGE_ITERS=${BENCH_ITERATIONS:-3}
    RAYS="--rays 65536"
else
    STAGE_SIZE=${BENCH_SIZE:-512x512}
    STAGE_ITERS=${BENCH_ITERATIONS:-8}
    RAYS=
fi
tmp=${TMPDIR:-/tmp}/mcpm-bench.$$
mkdir -p "$tmp"
trap '[ -n "${BENCH_KEEP:-}" ] || rm -rf "$tmp"' EXIT
: >"$tmp/samples"

# get KEY FILE: the value of KEY= in a --stats file
get() { sed -n "s/^$1=//p" "$2"; }

# sample KEY VALUE: one run's value of a figure (medians are taken at the end)
sample() { printf 'S %s %s\n' "$1" "$2" >>"$tmp/samples"; }

# Rows of raybench's tables as figures: NAME.SET.1t.mrays, NAME.SET.Nt.mrays
# (raybench's own median [min..max] over its passes) and NAME.bvh.build_ms.
raybench_figures() {
    sed 's/\[/ /g; s/\]/ /g; s/\.\./ /g; s/%//g; s/\([0-9]\)\/\([0-9]\)/\1 \2/g' "$1" | awk -v nt="$THREADS" '
        /^raybench: / { p = $2; sub(/:$/, "", p); sub(/.*\//, "", p); sub(/\.[^.]*$/, "", p) }
        /^  BVH build / { printf "F %s.bvh.build_ms %s %s %s\n", p, $3, $3, $3 }
        /^  (primary|incoherent|shadow) +[0-9]/ {
            printf "F %s.%s.1t.mrays %s %s %s\n", p, $1, $4, $5, $6
            if (NF >= 15) printf "F %s.%s.%dt.mrays %s %s %s\n", p, $1, nt, $10, $11, $12
        }' >>"$tmp/samples"
}

# CPU seconds (user + system) of this shell's finished children so far.
# (`times` itself must run in this shell, not in a pipe or $(...).)
child_cpu() {
    times >"$tmp/times"
    awk 'NR == 2 { for (i = 1; i <= 2; i++) { split($i, t, "m"); c += t[1] * 60 + t[2] } print c }' "$tmp/times"
}

# One mcpm run of the stage benchmark into $tmp/run-THREADS.txt; its CPU
# seconds go to $tmp/cpu-THREADS (on a shared machine a 2-thread run may
# not get 2 cores: the cpu_share figure says how much it got).
stage_run() {
    child_cpu >"$tmp/cpu0"
    "$BUILD/mcpm" --quiet --algo "$2" --threads "$3" --seed "$4" --size "$STAGE_SIZE" \
        --iterations "$STAGE_ITERS" $PHOTONS --stats "$tmp/run-$3.txt" -o "$tmp/run.pfm" \
        "scenes/$1.scene"
    child_cpu >"$tmp/cpu1"
    paste "$tmp/cpu0" "$tmp/cpu1" | awk '{ print $2 - $1 }' >"$tmp/cpu-$3"
}

# The figures of one pair of runs (1 thread in A, N threads in B) of scene S, algo G.
stage_figures() {
    k=$1.$2
    awk -v k="$k" -v nt="$THREADS" -v it="$STAGE_ITERS" '
        FNR == 1 { f++ }
        /^seconds\./ && !/^seconds\.total=/ {
            split($0, kv, "="); st = substr(kv[1], 9); s[f, st] = kv[2]
            if (f == 1) order[++n] = st
        }
        /^photons\.(deposited|emitted)=/ { split($0, kv, "="); ph[f, kv[1]] = kv[2] }
        END {
            # the iteration: the four stages (a finer stage, e.g. a kd-tree
            # build inside gather, must not be counted twice)
            for (g = 1; g <= 2; g++)
                t[g] = s[g, "pt"] + s[g, "photon_trace"] + s[g, "gather"] + s[g, "reconstruct"]
            printf "S %s.seconds.1t %.6g\nS %s.seconds.%dt %.6g\n", k, t[1] / it, k, nt, t[2] / it
            if (t[2] > 0) printf "S %s.scaling.%dt %.4f\n", k, nt, t[1] / t[2]
            for (i = 1; i <= n; i++) {
                st = order[i]; a = s[1, st]; b = s[2, st]
                if (a < 1e-4 * it) continue   # the stage did not run
                printf "S %s.%s.seconds.1t %.6g\nS %s.%s.seconds.%dt %.6g\n", k, st, a / it, k, st, nt, b / it
                if (b > 0) printf "S %s.%s.scaling.%dt %.4f\n", k, st, nt, a / b
                if (t[2] > 0) printf "S %s.%s.share %.4f\n", k, st, b / t[2]
            }
            d = ph[2, "photons.deposited"]; e = ph[2, "photons.emitted"]
            if (d > 0 && s[2, "photon_trace"] > 0) {
                printf "S %s.photons.deposit_rate %.4f\n", k, d / s[2, "photon_trace"] * 1e-6
                printf "S %s.photons.deposited_per_emitted %.4f\n", k, d / e
            }
        }' "$tmp/run-1.txt" "$tmp/run-$THREADS.txt" >>"$tmp/samples"
    sample "$k.memory.peak_bytes" "$(get memory.peak_bytes "$tmp/run-$THREADS.txt")"
    sample "$k.cpu_share.1t" "$(cpu_share 1)"
    sample "$k.cpu_share.${THREADS}t" "$(cpu_share "$THREADS")"
    # CPU seconds per iteration (set-up included): the load on a shared
    # machine stretches wall time but hardly the CPU time a run needs
    sample "$k.cpu_seconds.1t" "$(awk -v it="$STAGE_ITERS" '{ printf "%.6g", $1 / it }' "$tmp/cpu-1")"
}

# cpu_share N: CPU seconds / (wall seconds x N) of the last N-thread run
cpu_share() {
    echo "$(cat "$tmp/cpu-$1") $(get seconds.total "$tmp/run-$1.txt") $1" |
        awk '{ printf "%.3f", ($2 > 0 ? $1 / ($2 * $3) : 0) }'
}

# Stage seconds of every scene and algorithm, 1 thread against N side by
# side; the order of the pair alternates so that neither always runs first.
stages() {
    # the paper's photon budget per pass at 512x512, scaled by the pixel count
    PHOTONS=$(echo "$STAGE_SIZE" | awk -Fx '{ k = $1 * $2 / 262144
        printf "--photons-deposit %d --photons-emit %d", 50000 * k + 0.5, 400000 * k + 0.5 }')
    for s in cornell ring shapes; do
        for a in pt hybrid sppm; do
            r=1
            tries=0
            while [ "$r" -le "$RUNS" ] && [ "$tries" -lt $((3 * RUNS)) ]; do
                tries=$((tries + 1))
                if [ $((tries % 2)) = 1 ]; then
                    stage_run "$s" "$a" 1 "$r"; stage_run "$s" "$a" "$THREADS" "$r"
                else
                    stage_run "$s" "$a" "$THREADS" "$r"; stage_run "$s" "$a" 1 "$r"
                fi
                # BENCH_MIN_CPU: a pair counts only if both runs got their cores
                if awk -v x="$(cpu_share 1)" -v y="$(cpu_share "$THREADS")" -v m="$MIN_CPU" \
                    'BEGIN { exit !(x >= m && y >= m) }'; then
                    stage_figures "$s" "$a"
                    r=$((r + 1))
                fi
            done
            printf '  %s %s: %d of %d pairs counted\n' "$s" "$a" $((r - 1)) "$tries"
        done
    done
}

# convergence's summary as figures: SCENE.ALGO.rel_rmse at the last
# checkpoint and SCENE.rmse_ratio.hybrid_pt / hybrid_sppm (the tool reports
# medians only, so min = max = median).
convergence_figures() {
    awk -v p="$2" '
        /^  (pt|hybrid|sppm) / { last[$1] = $5 }
        /^equal-time rmse ratio/ { r = $4; sub(/\//, "_", r); printf "F %s.rmse_ratio.%s %s %s %s\n", p, r, $6, $6, $6 }
        END { split("pt hybrid sppm", al, " ")
              for (i = 1; i <= 3; i++) if (al[i] in last)
                  printf "F %s.%s.rel_rmse %s %s %s\n", p, al[i], last[al[i]], last[al[i]], last[al[i]] }
    ' "$1" >>"$tmp/samples"
}

# Median, min and max of each figure's samples, in the order first seen.
write_bench() {
    {
        printf '# mcpm make bench: commit %s, %s\n' \
            "${BENCH_COMMIT:-$(git describe --always --dirty 2>/dev/null || echo unknown)}" "$(date -u '+%Y-%m-%d %H:%M UTC')"
        printf '# quick=%s runs=%s threads=%s min_cpu=%s stage_size=%s stage_iterations=%s size=%s seconds=%s\n' \
            "$QUICK" "$RUNS" "$THREADS" "$MIN_CPU" "$STAGE_SIZE" "$STAGE_ITERS" "$SIZE" "$SECONDS_PER"
        printf "# load average (1, 5, 15 min) at the end: %s\n" "$(cut -d" " -f1-3 /proc/loadavg 2>/dev/null || echo unknown)"
        printf '# key=median min max (docs/performance.md, "make bench: build/bench.txt")\n'
        awk '
            $1 == "F" { if (!($2 in n)) order[++m] = $2; n[$2] = -1; fin[$2] = $3 " " $4 " " $5 }
            $1 == "S" { if (!($2 in n)) order[++m] = $2; v[$2, ++n[$2]] = $3 }
            END {
                for (i = 1; i <= m; i++) {
                    k = order[i]
                    if (n[k] < 0) { print k "=" fin[k]; continue }
                    c = n[k]
                    for (a = 2; a <= c; a++)   # insertion sort: a handful of runs
                        for (b = a; b > 1 && v[k, b - 1] > v[k, b]; b--) {
                            x = v[k, b]; v[k, b] = v[k, b - 1]; v[k, b - 1] = x
                        }
                    med = c % 2 ? v[k, (c + 1) / 2] : (v[k, c / 2] + v[k, c / 2 + 1]) / 2
                    print k "=" med " " v[k, 1] " " v[k, c]
                }
            }' "$tmp/samples"
    } >"$tmp/bench.txt"
    mv "$tmp/bench.txt" "$OUT"
    echo "wrote $OUT ($(grep -c = "$OUT") figures)"
}

echo "== ray throughput"
"$BUILD/raybench" --threads "$THREADS" --min-cpu "$(echo "$MIN_CPU" | awk '{ print 100 * $1 }')" $RAYS scenes/cornell.scene ${OBJ:+"$OBJ"} | tee "$tmp/raybench.txt"
raybench_figures "$tmp/raybench.txt"

echo
echo "== seconds per stage, 1 vs $THREADS threads ($STAGE_SIZE, $STAGE_ITERS iterations, $RUNS pairs)"
stages

if [ "$QUICK" != 1 ]; then
    for s in cornell ring shapes; do
        echo
        echo "== accuracy vs time: scenes/$s.scene ($SIZE, $SECONDS_PER s, median of $RUNS runs)"
        "$BUILD/convergence" --size "$SIZE" --seconds "$SECONDS_PER" --runs "$RUNS" "scenes/$s.scene" |
            tee "$tmp/conv.txt"
        convergence_figures "$tmp/conv.txt" "$s"
    done
fi
echo
write_bench

if [ "$QUICK" != 1 ]; then
    echo
    echo "== the paper's Tables 1 and 2 (equal time, ${TABLE_SECONDS:-20} s per run, 512x512)"
    sh tools/results/tables.sh "$BUILD" "${TABLE_SECONDS:-20}" 512x512
fi
