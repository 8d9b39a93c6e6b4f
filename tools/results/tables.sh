#!/bin/sh
# tools/results/tables.sh -- the paper's Tables 1 and 2 at equal wall time, from
# mcpm's own --stats:  sh tools/results/tables.sh [BUILD] [SECONDS] [SIZE]
#
# Table 1: caustic contributions the hybrid's PT excluded (direct: strings
#          ending D S+ L; indirect: ending D S+ D L), photons deposited and
#          emitted.
# Table 2: iterations and seconds per stage (PT, photon tracing, gather,
#          reconstruction) for hybrid, pt and sppm.
# One run per cell on a shared machine: read the ratios, not the seconds.
set -e
BUILD=${1:-build}
T=${2:-20}
SIZE=${3:-512x512}
tmp=${TMPDIR:-/tmp}/mcpm-tables.$$
mkdir -p "$tmp"
trap 'rm -rf "$tmp"' EXIT

get() { sed -n "s/^$1=//p" "$2"; }

printf '# %s s per run, %s, %s\n' "$T" "$SIZE" "$(date -u +%Y-%m-%d)"
printf '\nTable 1 (hybrid)\n'
printf '%-8s %14s %14s %12s %12s\n' scene excl.direct excl.indirect deposited emitted
for s in cornell ring shapes; do
    "$BUILD/mcpm" --quiet --time "$T" --size "$SIZE" --stats "$tmp/$s-hybrid.txt" \
        -o "$tmp/$s-hybrid.pfm" "scenes/$s.scene"
    f="$tmp/$s-hybrid.txt"
    printf '%-8s %14s %14s %12s %12s\n' "$s" "$(get excluded.direct_caustic "$f")" \
        "$(get excluded.indirect_caustic "$f")" "$(get photons.deposited "$f")" \
        "$(get photons.emitted "$f")"
done
printf '\nTable 2\n'
printf '%-8s %-7s %10s %9s %9s %9s %9s\n' scene algo iterations pt_s photon_s gather_s recon_s
for s in cornell ring shapes; do
    for a in hybrid pt sppm; do
        f="$tmp/$s-$a.txt"
        [ -f "$f" ] || "$BUILD/mcpm" --quiet --algo "$a" --time "$T" --size "$SIZE" --stats "$f" \
            -o "$tmp/$s-$a.pfm" "scenes/$s.scene"
        printf '%-8s %-7s %10s %9.1f %9.1f %9.1f %9.2f\n' "$s" "$a" "$(get iterations "$f")" \
            "$(get seconds.pt "$f")" "$(get seconds.photon_trace "$f")" \
            "$(get seconds.gather "$f")" "$(get seconds.reconstruct "$f")"
    done
done
