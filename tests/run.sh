#!/bin/sh
# tests/run.sh -- run every test binary given on the command line, print each
# one's output, and close with the one line "N passed, N failed" (the sum of
# the "# NAME: P checks passed, F failed" lines; a binary that crashes or
# prints no tally counts as one failure).  Exit 1 if anything failed.
# RUN may name a wrapper (e.g. RUN=qemu-s390x, RUN="valgrind -q").
passed=0
failed=0
for t in "$@"; do
    out=$(${RUN:-} "$t" 2>&1)
    rc=$?
    printf '%s\n' "$out"
    line=$(printf '%s\n' "$out" | grep -E '^# .*: [0-9]+ checks passed, [0-9]+ failed$' | tail -n 1)
    if [ -z "$line" ]; then
        echo "FAIL $t: exited $rc without a tally"
        failed=$((failed + 1))
        continue
    fi
    p=$(printf '%s\n' "$line" | sed -E 's/.*: ([0-9]+) checks passed, ([0-9]+) failed$/\1/')
    f=$(printf '%s\n' "$line" | sed -E 's/.*: ([0-9]+) checks passed, ([0-9]+) failed$/\2/')
    passed=$((passed + p))
    failed=$((failed + f))
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
        echo "FAIL $t: exit status $rc"
        failed=$((failed + 1))
    fi
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
