# tools/ports/native.sh -- sourced by cross.sh, windows.sh and baremetal.sh:
# the native reference a port's renders are compared with, and the one
# render every port runs, in one place (tools/README.md).
#
#   . tools/ports/native.sh          from the repository root
#   port_native SCRIPT SPEC...       build $port_nat/mcpm and rmse (log:
#                                    $port_nat.log) and render each SPEC into
#                                    $port_nat/img/NAME.pfm; on a failure
#                                    print "SCRIPT: ..." and the closing
#                                    "0 passed, 1 failed", and exit 1
#   port_render PREFIX OUT SPEC      render SPEC with PREFIX (the binary, and
#                                    a wrapper before it: qemu, wine) to OUT
#   port_name SPEC                   NAME of SPEC: ALGO-SCENE-THREADS
#   port_compare REF OUT             port_same = bit-identical or differs,
#                                    port_rel = relative RMSE of OUT to REF
#
# SPEC is ALGO:SCENE[:THREADS[:anything]], THREADS 1 when left out.  The
# render: 16x16, 2 iterations, 5,000 photons per pass, --quiet.  JOBS sets
# make -j (2).
port_nat=build/cross-native

port_field() { # SPEC N [DEFAULT]
    v=$(echo "$1" | cut -d: -f"$2" -s)
    [ "$2" = 1 ] && v=$(echo "$1" | cut -d: -f1)
    echo "${v:-${3:-}}"
}
port_name() {
    echo "$(port_field "$1" 1)-$(port_field "$1" 2)-$(port_field "$1" 3 1)"
}
port_render() {
    $1 --quiet --size 16x16 --iterations 2 --photons-deposit 5000 --algo "$(port_field "$3" 1)" \
        --threads "$(port_field "$3" 3 1)" -o "$2" "scenes/$(port_field "$3" 2).scene"
}
port_native() {
    script=$1
    shift
    echo "=== native reference ($port_nat)"
    mkdir -p $port_nat/img
    if ! make -j"${JOBS:-2}" BUILD=$port_nat $port_nat/mcpm $port_nat/rmse >$port_nat.log 2>&1; then
        tail -n 20 $port_nat.log
        echo "$script: native build failed (log: $port_nat.log)"
        echo "0 passed, 1 failed"
        exit 1
    fi
    for spec in "$@"; do
        port_render $port_nat/mcpm "$port_nat/img/$(port_name "$spec").pfm" "$spec" 2>/dev/null || {
            echo "$script: native render $spec failed"
            echo "0 passed, 1 failed"
            exit 1
        }
    done
}
port_compare() {
    if cmp -s "$1" "$2"; then port_same=bit-identical; else port_same=differs; fi
    # The reference goes second: rmse divides by the mean of B.
    port_rel=$($port_nat/rmse "$2" "$1" | sed -n 's/^rel_rmse=//p')
}
