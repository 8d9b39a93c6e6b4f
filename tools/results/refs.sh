#!/bin/sh
# tools/results/refs.sh -- the references of docs/results.md, in scenes/ref/:
#   sh tools/results/refs.sh [BUILD]         (REFS_SECONDS per half, default 120)
#
# Each scene is rendered at 256x256 by PT and by the hybrid, each as two
# independent halves (different seeds), for REFS_SECONDS of wall time per
# half.  The halves measure the estimate's own noise (their RMSE / 2 is the
# RMSE of their mean, if they are independent); PT against the hybrid
# measures the two methods' disagreement, which bounds the bias of either.
# build/refcombine then writes scenes/ref/SCENE.pfm from the four:
# PT's mean of halves, except in the 16x16 tiles where PT's noise (judged
# on the 8 tiles around) is more than twice the hybrid's (the Ring's
# cardioid under its small light), which take the hybrid's mean, and
# bounds the bias those tiles share with the hybrid [scenes/ref/README.md].  glass_point's light
# is inside glass, where PT cannot reach it: its reference is the hybrid's.
#
# The halves (about 0.8 MB each) stay in BUILD/refs and are reused when
# present (REFS_FORCE=1 renders them again), so a run that was stopped
# resumes.  An image depends only on scene, seed and iterations, so the
# iterations written to BUILD/refs/*.txt reproduce each half exactly with
# --iterations instead of --time.  REFS_COMMIT names the commit in an
# exported tree (no .git there).
set -e
BUILD=${1:-build}
T=${REFS_SECONDS:-120}
SIZE=256x256
SCENES=${REFS_SCENES:-cornell ring shapes glass_point}
OUT=${REFS_OUT:-scenes/ref}
# The paper's photons per pixel (50,000 stored / 400,000 emitted at 512x512).
PH="--photons-deposit 12500 --photons-emit 100000"
D="$BUILD/refs"
mkdir -p "$D" "$OUT"

get() { sed -n "s/^$1=//p" "$2"; }
getd() { v=$(get "$1" "$2"); printf '%s' "${v:--}"; } # "-" where a key is absent

# half SCENE ALGO SEED: one half, skipped when its image and stats exist.
half() {
    f="$D/$1-$2-$3"
    if [ -f "$f.pfm" ] && [ -f "$f.txt" ] && [ -z "$REFS_FORCE" ]; then
        return 0
    fi
    printf 'refs: %s %s seed %s, %s s ...\n' "$1" "$2" "$3" "$T" >&2
    # shellcheck disable=SC2086
    "$BUILD/mcpm" --quiet --algo "$2" --seed "$3" --time "$T" --size "$SIZE" $PH \
        --stats "$f.txt" -o "$f.pfm" "scenes/$1.scene"
    printf 'refs: %s %s seed %s: %s iterations, %s s\n' "$1" "$2" "$3" \
        "$(get iterations "$f.txt")" "$(get seconds.total "$f.txt")" >&2
}

for s in $SCENES; do
    if [ "$s" != glass_point ]; then
        half "$s" pt 901
        half "$s" pt 902
    fi
    half "$s" hybrid 911
    half "$s" hybrid 912
done
# stats SCENE ALGO SEED: the half's key lines for the report.
stats() {
    f="$D/$1-$2-$3.txt"
    printf '%s.%s.iterations=%s\n%s.%s.seconds=%s\n' "$2" "$3" "$(get iterations "$f")" \
        "$2" "$3" "$(get seconds.total "$f")"
}

# The report scenes/ref/SCENE.txt: key=value lines that tools/results/results.sh
# reads (ref.noise_rel_rmse is the noise floor of its plots).
for s in $SCENES; do
    r="$OUT/$s.txt"
    if [ "$s" = glass_point ]; then
        "$BUILD/refcombine" --out "$OUT/$s.pfm" --report "$r.tmp" \
            --hybrid "$D/$s-hybrid-911.pfm" "$D/$s-hybrid-912.pfm"
    else
        "$BUILD/refcombine" --out "$OUT/$s.pfm" --report "$r.tmp" \
            --pt "$D/$s-pt-901.pfm" "$D/$s-pt-902.pfm" \
            --hybrid "$D/$s-hybrid-911.pfm" "$D/$s-hybrid-912.pfm"
    fi
    {
        printf 'scene=scenes/%s.scene\nsize=%s\nseconds_per_half=%s\nphotons=%s\n' \
            "$s" "$SIZE" "$T" "$PH"
        printf 'commit=%s\n' "${REFS_COMMIT:-$(git describe --always --dirty 2>/dev/null || echo unknown)}"
        if [ "$s" != glass_point ]; then
            stats "$s" pt 901
            stats "$s" pt 902
        fi
        stats "$s" hybrid 911
        stats "$s" hybrid 912
        cat "$r.tmp"
    } > "$r"
    rm -f "$r.tmp"
    printf 'refs: %s -> %s, noise %s\n' "$s" "$OUT/$s.pfm" "$(get ref.noise_rel_rmse "$r")" >&2
done

# scenes/ref/README.md, from the reports of every scene present.
readme() {
    cat <<'HEAD'
# References for docs/results.md

Written by `sh tools/results/refs.sh` (do not edit: run it again). Each
`SCENE.pfm` is a 256x256 linear-RGB PFM of `scenes/SCENE.scene`, the
reference `make results` measures against; `SCENE.txt` holds the numbers
below as `key=value` lines (`ref.noise_rel_rmse` is the plots' noise floor).

How each was made: PT and the hybrid each render the scene twice with
different seeds (PT 901 and 902, hybrid 911 and 912) for the same wall
time, with the paper's photons per pixel (12,500 stored / 100,000 emitted
per pass at 256x256), 2 spp per iteration. The two halves of one estimator
are independent, so the RMSE between them is sqrt(2) times one half's
noise and twice the noise of their mean.

The reference is PT's mean of halves, except in each 16x16 tile where
PT's noise is more than twice the hybrid's (in standard deviation): there
it is the hybrid's mean. PT is unbiased but cannot converge what only
specular chains reach from a small light (the Ring's cardioid, the
caustics under the glass spheres). The choice of a tile is judged on the
8 tiles around it, not on the tile itself: PT's noise is skewed (rare
bright caustic samples), so a tile whose own halves happen to hold few of
them looks both quiet and dark, and choosing on its own noise would keep
the dark tiles (tests/tools/test_refcombine.c: 0.7 of a tile's noise too low).

The hybrid's photon part is consistent, not unbiased (its kernel bias,
docs/edge-bias.md), so the reference shares the hybrid's bias in the tiles
it takes from the hybrid. That is measured, not assumed away: PT's mean
minus the hybrid's, squared, minus both their variances, estimates the
squared bias between them pixel by pixel (E[d^2] = bias^2 + var_PT +
var_hybrid for independent renders). Summed over the whole image it is
the `excess`; over the tiles taken from the hybrid it is the `shared
bias`, what a hybrid run measured against this reference may hide of its
own bias. Each comes with an upper bound at two standard errors, the
tiles taken as independent samples. docs/results.md counts the bound
against the hybrid in its worst-case ratio. glass_point's light sits
inside glass, where PT cannot reach it (`--algo pt` warns): its reference
is the hybrid's alone and its bias is not bounded. The tiles taken from
the hybrid are listed in `SCENE.txt` (`tile.hybrid=x,y,w,h`).

An image depends only on the scene, the seed and the iterations, so each
half is reproduced exactly by

    build/mcpm --algo ALGO --seed SEED --iterations N --size 256x256 \
        --photons-deposit 12500 --photons-emit 100000 -o half.pfm scenes/SCENE.scene

with N from the table (the runs themselves used `--time SECONDS`), and
`build/refcombine --out SCENE.pfm --pt PT1 PT2 --hybrid H1 H2`
combines them. Relative RMSE = RMSE over pixels and channels / the
reference's mean.

| scene | seconds per half | PT iterations (901, 902) | hybrid iterations (911, 912) | PT halves | hybrid halves | reference noise | PT vs hybrid | from noise alone | excess (bound) | shared bias (bound) | tiles from the hybrid | commit |
|---|---|---|---|---|---|---|---|---|---|---|---|---|
HEAD
    for f in "$OUT"/*.txt; do
        [ -f "$f" ] || continue
        s=$(basename "$f" .txt)
        printf '| %s | %s | %s, %s | %s, %s | %s | %s | %s | %s | %s | %s (%s) | %s (%s) | %s of %s | %s |\n' \
            "$s" "$(getd seconds_per_half "$f")" \
            "$(getd pt.901.iterations "$f")" "$(getd pt.902.iterations "$f")" \
            "$(getd hybrid.911.iterations "$f")" "$(getd hybrid.912.iterations "$f")" \
            "$(getd pt.halves_rel_rmse "$f")" "$(getd hybrid.halves_rel_rmse "$f")" \
            "$(getd ref.noise_rel_rmse "$f")" "$(getd pt_hybrid.rel_rmse "$f")" \
            "$(getd pt_hybrid.expected_from_noise "$f")" \
            "$(getd pt_hybrid.excess_rel_rmse "$f")" "$(getd pt_hybrid.excess_upper "$f")" \
            "$(getd ref.shared_bias_rel_rmse "$f")" "$(getd ref.shared_bias_upper "$f")" \
            "$(getd tiles.hybrid "$f")" "$(getd tiles.total "$f")" "$(getd commit "$f")"
    done
    printf '\nThe wall seconds of each half (%s per half was asked):\n\n' "$T"
    for f in "$OUT"/*.txt; do
        [ -f "$f" ] || continue
        printf -- '- %s: %s\n' "$(basename "$f" .txt)" \
            "$(grep '\.seconds=' "$f" | tr '\n' ' ')"
    done
    if [ -f "$OUT/NOTES.md" ]; then
        printf '\n'
        cat "$OUT/NOTES.md"
    fi
}
readme > "$OUT/README.md.tmp"
mv "$OUT/README.md.tmp" "$OUT/README.md"
