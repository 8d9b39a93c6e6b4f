#!/bin/sh
# tools/ports/mutants.sh -- `make mutants`: the test suite must fail for every
# deliberate estimator error in tests/mutants/*.patch (docs/verification.md).
#
#   sh tools/ports/mutants.sh [BUILD] [PATCH...]    (default: build, every patch)
#
# The working tree's tracked files (git ls-files, with their uncommitted
# changes) are copied to BUILD/mutants/base and built once (-O2, parallel);
# the unmutated suite must pass there.  Then each patch is applied to a
# copy of that tree (timestamps kept, so only the patched files and what
# depends on them rebuild), the tests below are built and run in order,
# and the first one that fails kills the mutant.  Each patch prints one
# line, killed / SURVIVED / STALE (no longer applies: regenerate it) /
# BROKEN (does not compile); the last line is "N passed, N failed", where a
# killed mutant is a pass.  Exit 1 if any mutant was not killed.
#
# A patch may name, in a line `# first: test_NAME`, the binary expected to
# kill it: that one runs first (the others still run if it passes), so a
# mutant that only a late, slow test sees does not wait for all before it.
#
# Only the test binaries that can see an estimator error run (the parser,
# image, DFA, scheduler and CLI tests cannot); cheapest first.
# MUTANT_TESTS="test_a test_b" runs others instead (e.g. one binary alone,
# to see which mutants it kills by itself).  JOBS sets make's parallelism
# (default 2).
set -u
BUILD=${1:-build}
[ $# -gt 0 ] && shift
TESTS=${MUTANT_TESTS:-"test_stats test_warp test_bsdf test_photon test_sppm test_radius test_estimators test_bias test_render test_stability test_roulette test_edge test_aim test_lambert test_variance test_passes test_balance test_target test_shading test_ckpt test_bad"}
JOBS=${JOBS:-2}
root=$(pwd)
scratch=$BUILD/mutants
base=$scratch/base

case $scratch in /*) ;; *) scratch=$root/$scratch; base=$scratch/base ;; esac
[ -d tests/mutants ] || { echo "mutants: run from the repository root" >&2; exit 2; }
rm -rf "$scratch"
mkdir -p "$base"
# The working tree's tracked files (a tracked file deleted in the working
# tree is skipped).
git ls-files | while IFS= read -r f; do
    [ -f "$f" ] && printf '%s\n' "$f"
done | tar -cf - -T - | (cd "$base" && tar -xf -) || { echo "mutants: copy failed" >&2; exit 2; }

# mcpm and merge too: test_ckpt runs them (MCPM_BIN below)
targets="b/mcpm b/merge"
for t in $TESTS; do targets="$targets b/$t"; done

# build DIR: build the test binaries in DIR (quietly); status of make.
build() {
    (cd "$1" && make -j"$JOBS" OPT=-O2 BUILD=b $targets >make.log 2>&1)
}

# run DIR [FIRST]: run the tests in DIR in order, FIRST (if it is one of
# them) before the others; prints the first failing one.
run() {
    order=$TESTS
    if [ -n "${2:-}" ] && case " $TESTS " in *" $2 "*) true ;; *) false ;; esac; then
        order="$2 $(printf '%s\n' $TESTS | grep -vx "$2" | tr '\n' ' ')"
    fi
    for t in $order; do
        if ! (cd "$1" && MCPM_BIN=b/mcpm MCPM_TMP=b ./b/"$t" >"b/$t.log" 2>&1); then
            printf '%s\n' "$t"
            return 1
        fi
    done
    return 0
}

t0=$(date +%s)
if ! build "$base"; then
    echo "mutants: the unmutated tree does not build (see $base/make.log)"
    exit 1
fi
# MUTANTS_TRUST_BASE=1 (CI, where make test has just passed on this very
# tree) skips running the unmutated suite: a minute saved, nothing lost.
if [ "${MUTANTS_TRUST_BASE:-0}" = 1 ]; then
    echo "mutants: unmutated suite not rerun (MUTANTS_TRUST_BASE=1); $TESTS"
elif failed=$(run "$base"); then
    echo "mutants: unmutated suite passes ($(($(date +%s) - t0)) s); $TESTS"
else
    echo "mutants: the unmutated tree fails $failed (see $base/b/$failed.log)"
    exit 1
fi

if [ $# -eq 0 ]; then set -- tests/mutants/*.patch; fi
pass=0
fail=0
for p in "$@"; do
    name=$(basename "$p" .patch)
    m=$scratch/m
    rm -rf "$m"
    cp -pR "$base" "$m"
    case $p in /*) abs=$p ;; *) abs=$root/$p ;; esac
    s=$(date +%s)
    if ! (cd "$m" && patch -p1 -s --dry-run <"$abs" >/dev/null 2>&1 && patch -p1 -s <"$abs" >/dev/null 2>&1); then
        printf 'STALE    %-24s patch no longer applies\n' "$name"
        fail=$((fail + 1))
    elif ! build "$m"; then
        printf 'BROKEN   %-24s does not compile (%s)\n' "$name" "$(grep -m1 error "$m/make.log")"
        fail=$((fail + 1))
    elif killer=$(run "$m" "$(sed -n 's/^# first: *//p' "$abs" | head -n 1)"); then
        printf 'SURVIVED %-24s every test passed (%d s)\n' "$name" $(($(date +%s) - s))
        fail=$((fail + 1))
    else
        printf 'killed   %-24s by %s (%d s): %s\n' "$name" "$killer" $(($(date +%s) - s)) \
            "$(grep -m1 '^FAIL' "$m/b/$killer.log" | cut -c1-110)"
        pass=$((pass + 1))
    fi
done
rm -rf "$scratch/m"
echo "mutants: $(($(date +%s) - t0)) s"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
