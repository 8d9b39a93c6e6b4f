#!/bin/sh
# tools/ports/mutants.sh -- `make mutants`: the test suite must fail for every
# deliberate estimator error in tests/mutants/*.patch (docs/verification.md).
#
#   sh tools/ports/mutants.sh [BUILD] [PATCH...]    (default: build, every patch)
#
# The working tree's tracked files (git ls-files, with their uncommitted
# changes) are copied to BUILD/mutants/base and built once (-O2, parallel);
# the unmutated suite must pass there.  Then each patch is applied to a
# fresh copy of that tree (timestamps kept, so only the patched files and
# what depends on them rebuild), the tests below are built and run in
# order, and the first one that fails kills the mutant.  Each patch prints
# one line, killed / SURVIVED / STALE (no longer applies: regenerate it) /
# BROKEN (does not compile); the last line is "N passed, N failed", where a
# killed mutant is a pass.  Exit 1 if any mutant was not killed.
#
# A patch may name, in a line `# first: test_NAME`, the binary expected to
# kill it: that one runs first (the others still run if it passes), so a
# mutant that only a late, slow test sees does not wait for all before it.
# A patch of src/*.c files alone then builds mcpm, merge and that binary
# first (the library is all of src/, so every compile error shows there),
# and the other binaries only if the first one passes; a patch that
# touches anything else builds them all before any runs.
#
# A test binary stops at its first FAIL line: that line alone decides the
# mutant (a binary that prints one exits 1, tests/test.h), so the rest of
# its checks would change nothing.  Its output is line-buffered (stdbuf)
# for that, and it leads a process group of its own (perl's setpgrp: not
# a new session, which would also be a new scheduler autogroup, outside
# the caller's nice), so its children (mcpm, merge) stop with it.  Without
# stdbuf or perl, or with MUTANT_STOP_EARLY=0 (to see every check a
# mutant fails), every binary runs to its end, as a plain run would.
#
# MUTANT_WORKERS (default 2) patches are tested at the same time, each in
# its own copy of the base tree (BUILD/mutants/wN), the next free worker
# taking the next patch; the lines still come out in the patches' order.
#
# Only the test binaries that can see an estimator error run (the parser,
# image, DFA, scheduler and CLI tests cannot); cheapest first.
# MUTANT_TESTS="test_a test_b" runs others instead (e.g. one binary alone,
# to see which mutants it kills by itself).  JOBS sets make's parallelism
# for the base build (default 2; a worker's rebuild is make -j1).
set -u
BUILD=${1:-build}
[ $# -gt 0 ] && shift
TESTS=${MUTANT_TESTS:-"test_stats test_warp test_bsdf test_split test_shot test_photon test_sppm test_radius test_estimators test_bias test_render test_stability test_roulette test_edge test_aim test_lambert test_variance test_passes test_balance test_target test_shading test_ckpt test_bad"}
JOBS=${JOBS:-2}
WORKERS=${MUTANT_WORKERS:-2}
root=$(pwd)
scratch=$BUILD/mutants
base=$scratch/base

case $scratch in /*) ;; *) scratch=$root/$scratch; base=$scratch/base ;; esac
[ -d tests/mutants ] || { echo "mutants: run from the repository root" >&2; exit 2; }
case $WORKERS in '' | *[!0-9]* | 0) echo "mutants: MUTANT_WORKERS must be a positive number" >&2; exit 2 ;; esac
rm -rf "$scratch"
mkdir -p "$base"
# The working tree's tracked files (a tracked file deleted in the working
# tree is skipped).
git ls-files | while IFS= read -r f; do
    [ -f "$f" ] && printf '%s\n' "$f"
done | tar -cf - -T - | (cd "$base" && tar -xf -) || { echo "mutants: copy failed" >&2; exit 2; }

# mcpm and merge too: test_ckpt runs them (MCPM_BIN below); the fuzz
# harnesses: test_bad runs them from beside mcpm
targets="b/mcpm b/merge b/fuzz_scene b/fuzz_reader"
for t in $TESTS; do targets="$targets b/$t"; done
stop_early=0
if [ "${MUTANT_STOP_EARLY:-1}" = 1 ] && command -v stdbuf >/dev/null 2>&1 && command -v perl >/dev/null 2>&1; then
    stop_early=1
fi

# build DIR JOBS TARGET...: build the targets in DIR (quietly, the log
# appended to DIR/make.log); status of make.
build() {
    d=$1
    j=$2
    shift 2
    (cd "$d" && make -j"$j" OPT=-O2 BUILD=b "$@" >>make.log 2>&1 </dev/null)
}

# run_one DIR TEST: run b/TEST in DIR, its output in DIR/b/TEST.log;
# status 0 if it passed.  Stopped at its first FAIL line (see above).
run_one() {
    if [ $stop_early = 0 ]; then
        (cd "$1" && MCPM_BIN=b/mcpm MCPM_TMP=b ./b/"$2" >"b/$2.log" 2>&1 </dev/null)
        return
    fi
    rm -f "$1/b/$2.pid" "$1/b/$2.rc"
    # sh -c records its own pid, then becomes the test (exec), which perl
    # makes the leader of a new process group first.
    (cd "$1" && MCPM_BIN=b/mcpm MCPM_TMP=b sh -c 'echo $$ >"b/$1.pid"
        exec perl -e "setpgrp(0, 0); exec(@ARGV) or exit 127" stdbuf -oL ./b/"$1"' \
        sh "$2" >"b/$2.log" 2>&1 </dev/null
        echo $? >"b/$2.rc") &
    bg=$!
    while [ ! -s "$1/b/$2.rc" ]; do
        if grep -q '^FAIL' "$1/b/$2.log" 2>/dev/null; then
            kill -KILL "-$(cat "$1/b/$2.pid")" 2>/dev/null
            wait "$bg"
            return 1
        fi
        sleep 0.2
    done
    wait "$bg"
    [ "$(cat "$1/b/$2.rc")" = 0 ]
}

# run DIR [FIRST [REST]]: run the tests in DIR in order, FIRST (if it is
# one of them) before the others; prints the first failing one.  REST
# (optional): the targets to build after FIRST passed and before the
# others run; status 2 (and prints "build") if that build fails.
run() {
    order=$TESTS
    if [ -n "${2:-}" ]; then
        order="$2 $(printf '%s\n' $TESTS | grep -vx "$2" | tr '\n' ' ')"
    fi
    for t in $order; do
        if ! run_one "$1" "$t"; then
            printf '%s\n' "$t"
            return 1
        fi
        if [ "$t" = "${2:-}" ] && [ -n "${3:-}" ]; then
            # shellcheck disable=SC2086 # $3 is a list
            build "$1" 1 $3 || { printf 'build\n'; return 2; }
        fi
    done
    return 0
}

t0=$(date +%s)
# shellcheck disable=SC2086 # $targets is a list
if ! build "$base" "$JOBS" $targets; then
    echo "mutants: the unmutated tree does not build (see $base/make.log)"
    exit 1
fi
# MUTANTS_TRUST_BASE=1 (CI, where make test passes on this very tree)
# skips running the unmutated suite: a minute saved, nothing lost.
if [ "${MUTANTS_TRUST_BASE:-0}" = 1 ]; then
    echo "mutants: unmutated suite not rerun (MUTANTS_TRUST_BASE=1); $TESTS"
elif failed=$(run "$base"); then
    echo "mutants: unmutated suite passes ($(($(date +%s) - t0)) s); $TESTS"
else
    echo "mutants: the unmutated tree fails $failed (see $base/b/$failed.log)"
    exit 1
fi

# one PATCH DIR: test one mutant in DIR (a fresh copy of the base tree);
# prints its line.
one() {
    name=$(basename "$1" .patch)
    m=$2
    rm -rf "$m"
    cp -pR "$base" "$m"
    : >"$m/make.log"
    s=$(date +%s)
    first=$(sed -n 's/^# first: *//p' "$1" | head -n 1)
    case " $TESTS " in *" $first "*) ;; *) first="" ;; esac
    now=$targets
    rest=""
    # only src/*.c patched: the first binary can run before the others link
    if [ -n "$first" ] && ! sed -n 's/^+++ [^/]*\/\([^ 	]*\).*/\1/p' "$1" | grep -qv '^src/[^/]*\.c$'; then
        now="b/mcpm b/merge b/$first"
        rest=$targets
    fi
    if ! (cd "$m" && patch -p1 -s --dry-run <"$1" >/dev/null 2>&1 && patch -p1 -s <"$1" >/dev/null 2>&1); then
        printf 'STALE    %-24s patch no longer applies\n' "$name"
        return
    fi
    # shellcheck disable=SC2086 # $now is a list
    if ! build "$m" 1 $now; then
        printf 'BROKEN   %-24s does not compile (%s)\n' "$name" "$(grep -m1 'error:' "$m/make.log")"
        return
    fi
    killer=$(run "$m" "$first" "$rest")
    case $? in
    0) printf 'SURVIVED %-24s every test passed (%d s)\n' "$name" $(($(date +%s) - s)) ;;
    2) printf 'BROKEN   %-24s does not compile (%s)\n' "$name" "$(grep -m1 'error:' "$m/make.log")" ;;
    *) printf 'killed   %-24s by %s (%d s): %s\n' "$name" "$killer" $(($(date +%s) - s)) \
        "$(grep -m1 '^FAIL' "$m/b/$killer.log" | cut -c1-110)" ;;
    esac
}

# worker K: take the next patch nobody has taken (mkdir is atomic), test
# it in BUILD/mutants/wK, leave its line in res.I; until none is left.
worker() {
    i=0
    while IFS= read -r abs; do
        i=$((i + 1))
        mkdir "$scratch/claim.$i" 2>/dev/null || continue
        one "$abs" "$scratch/w$1" >"$scratch/res.$i.tmp" </dev/null
        mv "$scratch/res.$i.tmp" "$scratch/res.$i"
    done <"$scratch/list"
    rm -rf "$scratch/w$1"
    : >"$scratch/done.$1"
}

if [ $# -eq 0 ]; then set -- tests/mutants/*.patch; fi
: >"$scratch/list"
for p in "$@"; do
    case $p in /*) abs=$p ;; *) abs=$root/$p ;; esac
    printf '%s\n' "$abs" >>"$scratch/list"
done
k=0
while [ $k -lt "$WORKERS" ]; do
    k=$((k + 1))
    worker $k &
done
# The lines in the patches' order, each as soon as it and those before it
# are in.
pass=0
fail=0
i=0
while IFS= read -r abs; do
    i=$((i + 1))
    while [ ! -f "$scratch/res.$i" ]; do
        if [ "$(ls "$scratch" | grep -c '^done\.')" -ge "$WORKERS" ] && [ ! -f "$scratch/res.$i" ]; then
            printf 'BROKEN   %-24s no worker tested it\n' "$(basename "$abs" .patch)" >"$scratch/res.$i"
        fi
        sleep 0.5
    done
    cat "$scratch/res.$i"
    if grep -q '^killed ' "$scratch/res.$i"; then pass=$((pass + 1)); else fail=$((fail + 1)); fi
done <"$scratch/list"
wait
echo "mutants: $(($(date +%s) - t0)) s ($WORKERS workers)"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
