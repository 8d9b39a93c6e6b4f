#!/bin/sh
# tools/ports/baremetal.sh -- mcpm on bare metal: the ISO-only build (make
# PLATFORM=iso, no threads) compiled with arm-none-eabi-gcc and newlib for a
# Cortex-A15 with VFPv4, run on qemu-system-arm's `virt` board with
# semihosting.  argv, the scene files and the images go through semihosting
# file IO to the host.  The renders are bit-compared with x86-64 renders of
# the same scene, seed and iterations; docs/porting.md has the results.
#
#   sh tools/ports/baremetal.sh
#
# It installs nothing: without the tools it prints the apt-get line and
# exits 2 before building.  Steps:
#   1. native reference: make BUILD=build/cross-native mcpm rmse, renders
#   2. make PLATFORM=iso BUILD=build/baremetal CC=arm-none-eabi-gcc
#      CFLAGS="$BM_CPU" LDFLAGS="<semihosting, link at RAM, board files>"
#      mcpm test_sys test_rmath; the driver is mcpm's own main() wrapped by
#      tools/ports/baremetal/board.c (heap report), entered through
#      tools/ports/baremetal/start.S (turns the FPU on)
#   3. the unit tests test_sys and test_rmath on the board
#   4. each render on the board: `cmp` with the native PFM (pass/fail:
#      bit-identity is the point of this check), and its emulated time
# The closing line is "N passed, N failed"; the exit status 0, 1 on a
# failure, 2 when a tool is missing.
#
# Why these choices: `virt` has 1 GiB of RAM at 0x40000000 (the link
# address), so the render needs no memory tuning; the Cortex-M boards
# qemu has (mps2-an385/an505) have 4-16 MiB.  -mfloat-abi=hard with
# -mfpu=neon-vfpv4: gcc does not vectorise float code for NEON without
# -funsafe-math-optimizations (NEON flushes subnormals), so every float
# operation is an IEEE VFP one.
set -u

cd "$(dirname "$0")/../.." || exit 2
. tools/ports/native.sh
root=$(pwd)
jobs=${JOBS:-2}
BM_CPU=${BM_CPU:-"-mcpu=cortex-a15 -mfpu=neon-vfpv4 -mfloat-abi=hard"}
b=build/baremetal
nat=$port_nat
# ALGO:SCENE -- one thread (the build has none); 16x16, 2 iterations
renders="pt:cornell hybrid:cornell sppm:glass_point hybrid:ring"

missing=""
for tool in arm-none-eabi-gcc qemu-system-arm make cc cmp; do
    command -v "$tool" >/dev/null 2>&1 || missing="$missing $tool"
done
# shellcheck disable=SC2086 # BM_CPU is a list of flags
if command -v arm-none-eabi-gcc >/dev/null 2>&1 &&
    [ ! -f "$(arm-none-eabi-gcc $BM_CPU -print-file-name=librdimon.a)" ]; then
    missing="$missing newlib(librdimon.a)"
fi
if [ -n "$missing" ]; then
    echo "baremetal.sh: missing:$missing" >&2
    echo "baremetal.sh: install with (Debian 12):" >&2
    echo "  apt-get install -y --no-install-recommends gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm" >&2
    exit 2
fi

now() { date +%s; }
t_start=$(now)
passed=0
failed=0

# One run on the board: qemu-system-arm with the program and its arguments
# as semihosting argv (qemu splits arg= on commas; mcpm's have none).
mkdir -p $b
run=$b/run-board
cat >$run <<EOF
#!/bin/sh
elf=\$1
args=\$(printf '%s\n' "\$@" | sed 's/^/arg=/' | paste -sd, -)
exec qemu-system-arm -M virt -cpu cortex-a15 -m 1024 -nographic -net none -monitor none \\
    -semihosting-config enable=on,target=native,\$args -kernel "\$elf"
EOF
chmod +x $run

# shellcheck disable=SC2086 # $renders is a list
port_native baremetal.sh $renders

echo "=== board: make PLATFORM=iso BUILD=$b CC=arm-none-eabi-gcc CFLAGS=\"$BM_CPU\""
# shellcheck disable=SC2086 # BM_CPU is a list of flags
arm-none-eabi-gcc $BM_CPU -c tools/ports/baremetal/start.S -o $b/start.o &&
    arm-none-eabi-gcc $BM_CPU -std=c99 -Wall -Wextra -Werror -O2 -c tools/ports/baremetal/board.c \
        -o $b/board.o || {
    echo "FAIL baremetal: board files do not build"
    echo "$passed passed, 1 failed"
    exit 1
}
ld="$BM_CPU --specs=rdimon.specs -Wl,-Ttext-segment=0x40000000 -Wl,-e,board_reset -Wl,--wrap=main -Wl,--wrap=_sbrk"
ld="$ld $root/$b/start.o $root/$b/board.o"
bins="$b/mcpm"
for n in sys rmath; do ls tests/*/test_$n.c >/dev/null 2>&1 && bins="$bins $b/test_$n"; done
# The Makefile does not know the board objects: relink every time.
# shellcheck disable=SC2086 # $bins is a list
rm -f $bins
# shellcheck disable=SC2086 # $bins is a list
if ! make -j"$jobs" PLATFORM=iso BUILD=$b CC=arm-none-eabi-gcc CFLAGS="$BM_CPU" \
    LDFLAGS="$ld" $bins >$b.log 2>&1; then
    grep -E "error:|warning:" $b.log | head -n 20
    echo "FAIL baremetal: build failed (log: $b.log)"
    echo "$passed passed, 1 failed"
    exit 1
fi
arm-none-eabi-size $b/mcpm
t1=$(now)

echo "--- board: unit tests"
tests=""
for x in $bins; do [ "$x" != $b/mcpm ] && tests="$tests $x"; done
# shellcheck disable=SC2086 # $tests is a list
RUN=$run sh tests/run.sh $tests >$b/tests.log 2>&1
grep -E '^# [a-z_]+: [0-9]+ checks passed|^FAIL|^baremetal:' $b/tests.log
line=$(grep -E '^[0-9]+ passed, [0-9]+ failed$' $b/tests.log | tail -n 1)
if [ -z "$line" ]; then
    echo "FAIL baremetal: tests printed no closing line (log: $b/tests.log)"
    failed=$((failed + 1))
else
    # shellcheck disable=SC2086 # split "P passed, F failed"
    set -- $line
    passed=$((passed + $1))
    failed=$((failed + $3))
fi

echo "--- board: renders vs native (bit-identity)"
mkdir -p $b/img
for spec in $renders; do
    name=$(port_name "$spec")
    ref=$nat/img/$name.pfm
    out=$b/img/$name.pfm
    rm -f "$out"
    r0=$(date +%s.%N)
    port_render "$run $b/mcpm" "$out" "$spec" >$b/render.log 2>&1
    rc=$?
    r1=$(date +%s.%N)
    secs=$(echo "$r0 $r1" | awk '{printf "%.2f", $2 - $1}')
    heap=$(sed -n 's/^baremetal: heap peak \([0-9]*\) bytes$/\1/p' $b/render.log)
    stack=$(sed -n 's/^baremetal: stack depth \([0-9]*\) bytes.*/\1/p' $b/render.log)
    if [ $rc -ne 0 ] || [ ! -f "$out" ]; then
        cat $b/render.log
        echo "FAIL baremetal $name: render failed (exit $rc)"
        failed=$((failed + 1))
        continue
    fi
    port_compare "$ref" "$out"
    if [ "$port_same" = bit-identical ]; then
        echo "ok   baremetal $name: bit-identical, ${secs} s emulated, heap peak ${heap:-?} bytes, stack ${stack:-?} bytes"
        passed=$((passed + 1))
    else
        echo "FAIL baremetal $name: differs (rel_rmse=$port_rel), ${secs} s emulated"
        failed=$((failed + 1))
    fi
done

echo
echo "baremetal.sh: build $((t1 - t_start)) s, all $(($(now) - t_start)) s"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
