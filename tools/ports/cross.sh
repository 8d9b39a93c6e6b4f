#!/bin/sh
# tools/ports/cross.sh -- build mcpm for other architectures and run it under
# qemu-user: a unit-test subset, then small renders compared with the
# native ones.  docs/porting.md has the measured results.
#
#   sh tools/ports/cross.sh                  s390x and armhf (the default)
#   sh tools/ports/cross.sh s390x i686 mips  any of: s390x armhf i686 mips, or "all"
#
# It installs nothing.  Each target needs its cross gcc and qemu-user;
# without them it prints the apt-get line and exits 2 before building.
#
# Targets (per-target switches from the measurements in docs/porting.md):
#   s390x  64-bit big-endian   -fexcess-precision=fast  (else FLT_EVAL_METHOD=1)
#   armhf  32-bit, char is unsigned                     -D_FILE_OFFSET_BITS=64
#   i686   32-bit x86          -msse2 -mfpmath=sse      (else x87, FLT_EVAL_METHOD=2)
#   mips   32-bit big-endian                            -D_FILE_OFFSET_BITS=64
# -D_FILE_OFFSET_BITS=64 on the 32-bit targets: under qemu-user the host's
# 64-bit kernel hands out 64-bit directory offsets, and a 32-bit off_t
# readdir() then fails with EOVERFLOW (test_parse lists scenes/).
# Binaries are linked -static and run as `qemu-ARCH ./binary`: binfmt_misc
# is not assumed.  mcpm itself is reached through a two-line wrapper
# script, so test_cli's system()/exec calls work too.
#
# Into build/cross-TARGET (and build/cross-native for the reference):
#   make BUILD=build/cross-TARGET CC=... CFLAGS="..." LDFLAGS=-static all
# then  MCPM_BIN=wrapper MCPM_TMP=... RUN=qemu-ARCH sh tests/run.sh TESTS
# then  mcpm --size 16x16 --iterations 2 --photons-deposit 5000 --algo A
#             --threads T -o X.pfm SCENE
# natively and emulated: `cmp` says whether they are bit-identical
# (informational; CROSS_STRICT=1 makes a difference a failure), and
# `build/cross-native/rmse X.pfm NATIVE.pfm --max-rel TOL` is the pass/fail
# check (a NaN or infinite relative RMSE fails too).
#
# and a checkpoint written natively resumed on the target and back, each
# compared bit for bit with the same build's uninterrupted render.
# The tolerances are per render, set from measurements (docs/porting.md):
# builds whose float bits differ (s390x without -fexcess-precision=fast,
# x87 i686) stayed below 5e-6 on the cornell renders and 3e-4 on
# glass_point, while another --seed gives 1.8-2.1 and 0.26.  The ring's
# metal band makes photon paths chaotic: there last-bit differences
# decorrelate the whole caustic (0.40-0.46 measured, 0.63 for another
# seed), so its tolerance 1.0 only catches gross breakage (black, NaN,
# swapped bytes).
#
# Environment:
#   CROSS_TESTS  test names, default below (test_cli is left out by default:
#                its --preview check allows 1.5 s for the first iteration,
#                which takes about 4 s under qemu-s390x)
#   CROSS_TOL    one relative-RMSE tolerance for every render instead
#   CROSS_STRICT 1: a render that is not bit-identical counts as a failure
#   CROSS_CFLAGS replaces the per-target switches (for experiments, e.g.
#                CROSS_CFLAGS=-Wno-error=double-promotion sh tools/ports/cross.sh s390x)
#   JOBS         make -j (2)
# Output ends with "N passed, N failed" over all targets; the exit status is
# 0 when nothing failed, 1 otherwise, 2 when a tool is missing.
set -u

cd "$(dirname "$0")/../.." || exit 2
root=$(pwd)

tests_default="img pathexpr dfa kd sched bsdf sppm photon parse sys rmath"
tests=${CROSS_TESTS:-$tests_default}
tol_all=${CROSS_TOL:-}
strict=${CROSS_STRICT:-0}
jobs=${JOBS:-2}
# ALGO:SCENE:THREADS:TOL -- the threaded one checks pthreads under emulation
renders="pt:cornell:1:0.001 hybrid:cornell:2:0.001 sppm:glass_point:1:0.01 hybrid:ring:1:1.0"

# --- target table -------------------------------------------------------
t_cc() {
    case $1 in
    s390x) echo s390x-linux-gnu-gcc ;;
    armhf) echo arm-linux-gnueabihf-gcc ;;
    i686) echo i686-linux-gnu-gcc ;;
    mips) echo mips-linux-gnu-gcc ;;
    esac
}
t_qemu() {
    case $1 in
    s390x) echo qemu-s390x ;;
    armhf) echo qemu-arm ;;
    i686) echo qemu-i386 ;;
    mips) echo qemu-mips ;;
    esac
}
t_cflags() {
    case $1 in
    s390x) echo "-fexcess-precision=fast" ;;
    armhf) echo "-D_FILE_OFFSET_BITS=64" ;;
    i686) echo "-msse2 -mfpmath=sse -D_FILE_OFFSET_BITS=64" ;;
    mips) echo "-D_FILE_OFFSET_BITS=64" ;;
    esac
}
t_pkgs() {
    case $1 in
    s390x) echo "gcc-s390x-linux-gnu libc6-dev-s390x-cross" ;;
    armhf) echo "gcc-arm-linux-gnueabihf libc6-dev-armhf-cross" ;;
    i686) echo "gcc-i686-linux-gnu libc6-dev-i386-cross" ;;
    mips) echo "gcc-mips-linux-gnu libc6-dev-mips-cross" ;;
    esac
}

targets=${*:-s390x armhf}
[ "$targets" = all ] && targets="s390x armhf i686 mips"

# --- check the tools before building anything ---------------------------
missing=""
pkgs=""
for t in $targets; do
    case $t in
    s390x | armhf | i686 | mips) ;;
    *)
        echo "cross.sh: unknown target '$t' (known: s390x armhf i686 mips all)" >&2
        exit 2
        ;;
    esac
    for tool in "$(t_cc "$t")" "$(t_qemu "$t")"; do
        command -v "$tool" >/dev/null 2>&1 || missing="$missing $tool"
    done
    # A static link needs the target's libc.a (the libc6-dev-*-cross package).
    if command -v "$(t_cc "$t")" >/dev/null 2>&1 &&
        [ ! -f "$("$(t_cc "$t")" -print-file-name=libc.a)" ]; then
        missing="$missing libc.a-for-$t"
    fi
    pkgs="$pkgs $(t_pkgs "$t")"
done
for tool in make cc cmp; do
    command -v "$tool" >/dev/null 2>&1 || missing="$missing $tool"
done
if [ -n "$missing" ]; then
    echo "cross.sh: missing:$missing" >&2
    echo "cross.sh: install with (Debian 12):" >&2
    echo "  apt-get install -y --no-install-recommends$pkgs qemu-user" >&2
    exit 2
fi

# Keep only the tests that exist in this tree.
sel=""
for n in $tests; do
    if ls tests/*/test_$n.c >/dev/null 2>&1; then
        sel="$sel $n"
    else
        echo "cross.sh: no tests/*/test_$n.c, skipped"
    fi
done

now() { date +%s; }
passed=0
failed=0
t_start=$(now)

# --- native reference: mcpm, rmse and the renders (native.sh) -----------
. tools/ports/native.sh
nat=$port_nat
# shellcheck disable=SC2086 # $renders is a list
port_native cross.sh $renders

# A checkpoint crosses the byte order both ways (docs/farm.md): the native
# build writes one at iteration 2 and the target resumes it to 4, the
# target writes one and the native build resumes it; each resumed image
# (and its variance) must be bit-identical to the same build's
# uninterrupted 4 iterations.  $1 binary (with qemu), $2 folder, $3 name,
# $4 iterations, $5 extra options.
ckpt_render() {
    $1 --quiet --size 16x16 --photons-deposit 5000 --algo sppm --iterations "$4" \
        -o "$2/$3.pfm" --variance "$2/$3.var.pfm" $5 scenes/cornell.scene 2>"$2/$3.err"
}
ckpt_check() {
    if cmp -s "$2/$3.pfm" "$2/$4.pfm" && cmp -s "$2/$3.var.pfm" "$2/$4.var.pfm"; then
        echo "ok   $1: resumed bit-identical to the uninterrupted run"
        passed=$((passed + 1))
    else
        echo "FAIL $1: resumed image differs from the uninterrupted run: $(cat "$2/$3.err")"
        failed=$((failed + 1))
    fi
}
ckpt_render "$nat/mcpm" $nat/img ck-full 4 ""
ckpt_render "$nat/mcpm" $nat/img ck-half 2 "--checkpoint $nat/img/native.ckpt"


# --- each target ----------------------------------------------------------
for t in $targets; do
    cc=$(t_cc "$t")
    q=$(t_qemu "$t")
    fl=${CROSS_CFLAGS-$(t_cflags "$t")}
    b=build/cross-$t
    t0=$(now)
    echo
    echo "=== $t: make BUILD=$b CC=$cc CFLAGS=\"$fl\" LDFLAGS=-static all"
    mkdir -p "$b"
    if ! make -j"$jobs" BUILD="$b" CC="$cc" CFLAGS="$fl" LDFLAGS=-static all >"$b.log" 2>&1; then
        grep -E 'error:|warning:' "$b.log" | head -n 20
        echo "FAIL $t: build failed (log: $b.log)"
        failed=$((failed + 1))
        continue
    fi
    t1=$(now)
    wrap=$b/mcpm-qemu
    printf '#!/bin/sh\nexec %s "%s/%s/mcpm" "$@"\n' "$q" "$root" "$b" >"$wrap"
    chmod +x "$wrap"
    mkdir -p "$b/tmp" "$b/img"

    bins=""
    for n in $sel; do bins="$bins $b/test_$n"; done
    echo "--- $t: tests under $q:$sel"
    # shellcheck disable=SC2086 # $bins is a list
    MCPM_BIN="$wrap" MCPM_TMP="$b/tmp" RUN="$q" sh tests/run.sh $bins >"$b/tests.log" 2>&1
    grep -E '^# [a-z_]+: [0-9]+ checks passed|^FAIL' "$b/tests.log"
    line=$(grep -E '^[0-9]+ passed, [0-9]+ failed$' "$b/tests.log" | tail -n 1)
    if [ -z "$line" ]; then
        echo "FAIL $t: tests/run.sh printed no closing line (log: $b/tests.log)"
        failed=$((failed + 1))
    else
        # shellcheck disable=SC2086 # split "P passed, F failed"
        set -- $line
        passed=$((passed + $1))
        failed=$((failed + $3))
    fi
    t2=$(now)

    echo "--- $t: renders vs native (relative RMSE against the tolerance)"
    for spec in $renders; do
        name=$(port_name "$spec")
        tol=${tol_all:-$(port_field "$spec" 4)}
        ref=$nat/img/$name.pfm
        out=$b/img/$name.pfm
        rm -f "$out"
        if ! port_render "$q $b/mcpm" "$out" "$spec" 2>/dev/null; then
            echo "FAIL $t $name: render failed"
            failed=$((failed + 1))
            continue
        fi
        port_compare "$ref" "$out"
        same=$port_same
        rel=$port_rel
        ok=1
        $nat/rmse "$out" "$ref" --max-rel "$tol" >/dev/null || ok=0
        case $rel in *nan* | *inf* | "") ok=0 ;; esac
        [ "$strict" = 1 ] && [ "$same" != bit-identical ] && ok=0
        if [ $ok = 1 ]; then
            echo "ok   $t $name: $same, rel_rmse=$rel (tolerance $tol)"
            passed=$((passed + 1))
        else
            echo "FAIL $t $name: $same, rel_rmse=$rel (tolerance $tol)"
            failed=$((failed + 1))
        fi
    done
    echo "--- $t: checkpoints across the byte order"
    ckpt_render "$q $b/mcpm" "$b/img" ck-full 4 ""
    ckpt_render "$q $b/mcpm" "$b/img" ck-half 2 "--checkpoint $b/img/$t.ckpt"
    ckpt_render "$q $b/mcpm" "$b/img" ck-resumed 4 "--resume $nat/img/native.ckpt"
    ckpt_check "$t resumes a native checkpoint" "$b/img" ck-resumed ck-full
    ckpt_render "$nat/mcpm" "$nat/img" ck-resumed-$t 4 "--resume $b/img/$t.ckpt"
    ckpt_check "native resumes a $t checkpoint" "$nat/img" ck-resumed-$t ck-full
    t3=$(now)
    echo "--- $t: build $((t1 - t0)) s, tests $((t2 - t1)) s, renders $((t3 - t2)) s"
done

echo
echo "cross.sh: targets: $targets; $(($(now) - t_start)) s in all"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
