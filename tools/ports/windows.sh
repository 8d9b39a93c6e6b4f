#!/bin/sh
# tools/ports/windows.sh -- mcpm for Windows: make PLATFORM=iso THREADS=1 with
# x86_64-w64-mingw32-gcc (threads through sys.c on mingw-w64's winpthreads,
# linked -static), run under wine64.  The renders are bit-compared with the
# x86-64 Linux renders; docs/porting.md has the results.
#
#   sh tools/ports/windows.sh
#
# It installs nothing: without the tools it prints the apt-get line and
# exits 2 before building.  Steps:
#   1. native reference: make BUILD=build/cross-native mcpm rmse, renders
#   2. make PLATFORM=iso THREADS=1 BUILD=build/windows
#      CC=x86_64-w64-mingw32-gcc LDFLAGS=-static mcpm test_sys test_rmath
#      (gcc names them .exe)
#   3. the unit tests test_sys and test_rmath under wine
#   4. the renders under wine (one of them with --threads 2): `cmp` with
#      the native PFM is the pass/fail check
# The closing line is "N passed, N failed"; the exit status 0, 1 on a
# failure, 2 when a tool is missing.
#
# wine: a fresh WINEPREFIX in a temporary folder (removed at the end),
# WINEDEBUG=-all, and no Mono or Gecko (WINEDLLOVERRIDES), so the first
# start creates the prefix in about 10 s and asks nothing; every wine run
# is bounded by `timeout`.  Debian 12 installs wine64 as
# /usr/lib/wine/wine64 (the `wine` package would add /usr/bin/wine).
set -u

cd "$(dirname "$0")/../.." || exit 2
. tools/ports/native.sh
jobs=${JOBS:-2}
b=build/windows
nat=$port_nat
cc=x86_64-w64-mingw32-gcc
# ALGO:SCENE:THREADS, 16x16, 2 iterations, as tools/ports/cross.sh
renders="pt:cornell:1 hybrid:cornell:2 sppm:glass_point:1 hybrid:ring:1"

wine=$(command -v wine64 || command -v wine || true)
[ -z "$wine" ] && [ -x /usr/lib/wine/wine64 ] && wine=/usr/lib/wine/wine64
missing=""
for tool in $cc make cc cmp timeout; do
    command -v "$tool" >/dev/null 2>&1 || missing="$missing $tool"
done
[ -n "$wine" ] || missing="$missing wine64"
if command -v $cc >/dev/null 2>&1 && [ ! -f "$($cc -print-file-name=libwinpthread.a)" ]; then
    missing="$missing libwinpthread.a"
fi
if [ -n "$missing" ]; then
    echo "windows.sh: missing:$missing" >&2
    echo "windows.sh: install with (Debian 12):" >&2
    echo "  apt-get install -y --no-install-recommends gcc-mingw-w64-x86-64 wine64" >&2
    exit 2
fi

now() { date +%s; }
t_start=$(now)
passed=0
failed=0
WINEPREFIX=$(mktemp -d "${TMPDIR:-/tmp}/mcpm-wine.XXXXXX") || exit 2
WINEDEBUG=-all
WINEDLLOVERRIDES="mscoree,mshtml="
export WINEPREFIX WINEDEBUG WINEDLLOVERRIDES
wsrv=$(command -v wineserver || echo "$(dirname "$wine")/wineserver")
# Stop this prefix's wineserver before removing the prefix under it.
trap '"$wsrv" -k 2>/dev/null; rm -rf "$WINEPREFIX"' EXIT
run=$b/run-wine
mkdir -p $b
# Windows' C library writes "\r\n" to a text stream; the tallies are read
# by line, so the wrapper strips the "\r" and keeps the exit status.
cat >$run <<EOF
#!/bin/sh
out=\$(mktemp)
timeout 120 $wine "\$@" >"\$out"
rc=\$?
tr -d '\r' <"\$out"
rm -f "\$out"
exit \$rc
EOF
chmod +x $run

# shellcheck disable=SC2086 # $renders is a list
port_native windows.sh $renders

echo "=== windows: make PLATFORM=iso THREADS=1 BUILD=$b CC=$cc LDFLAGS=-static"
bins="$b/mcpm"
for n in sys rmath; do ls tests/*/test_$n.c >/dev/null 2>&1 && bins="$bins $b/test_$n"; done
# shellcheck disable=SC2086 # $bins is a list
if ! make -j"$jobs" PLATFORM=iso THREADS=1 BUILD=$b CC=$cc LDFLAGS=-static $bins >$b.log 2>&1; then
    grep -E 'error:|warning:' $b.log | head -n 20
    echo "FAIL windows: build failed (log: $b.log)"
    echo "$passed passed, 1 failed"
    exit 1
fi
t1=$(now)
# The first start creates the prefix; give it its own bounded run.
$run $b/mcpm.exe --version || echo "windows.sh: first wine start failed"
t2=$(now)

echo "--- windows: unit tests under wine"
tests=""
for x in $bins; do [ "$x" != $b/mcpm ] && tests="$tests $x.exe"; done
# shellcheck disable=SC2086 # $tests is a list
RUN=$run sh tests/run.sh $tests >$b/tests.log 2>&1
grep -E '^# [a-z_]+: [0-9]+ checks passed|^FAIL|^  ' $b/tests.log
line=$(grep -E '^[0-9]+ passed, [0-9]+ failed$' $b/tests.log | tail -n 1)
if [ -z "$line" ]; then
    echo "FAIL windows: tests printed no closing line (log: $b/tests.log)"
    failed=$((failed + 1))
else
    # shellcheck disable=SC2086 # split "P passed, F failed"
    set -- $line
    passed=$((passed + $1))
    failed=$((failed + $3))
fi

echo "--- windows: renders vs native (bit-identity)"
mkdir -p $b/img
for spec in $renders; do
    name=$(port_name "$spec")
    ref=$nat/img/$name.pfm
    out=$b/img/$name.pfm
    rm -f "$out"
    if ! port_render "$run $b/mcpm.exe" "$out" "$spec" || [ ! -f "$out" ]; then
        echo "FAIL windows $name: render failed"
        failed=$((failed + 1))
        continue
    fi
    port_compare "$ref" "$out"
    if [ "$port_same" = bit-identical ]; then
        echo "ok   windows $name: bit-identical"
        passed=$((passed + 1))
    else
        echo "FAIL windows $name: differs (rel_rmse=$port_rel)"
        failed=$((failed + 1))
    fi
done

echo
echo "windows.sh: build $((t1 - t_start)) s, first wine start $((t2 - t1)) s, all $(($(now) - t_start)) s"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
