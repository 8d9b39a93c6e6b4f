#!/bin/sh
# tools/results/noise_split.sh -- where the hybrid's noise lives, and what a
# lever acting on one part of the image could give at most
# (make noise-split; docs/results.md, "Where the hybrid's error lives"):
#   sh tools/results/noise_split.sh [BUILD]
#
# For each scene: the hybrid twice, NOISE_ITERATIONS iterations at
# NOISE_SIZE^2 with seeds 1 and 2 and the paper's photons per pixel, as
# docs/results.md runs it (50,000 / 400,000 per pass at 512^2; 736
# iterations are Cornell's 60 s there on 2 cores), and one short pt render whose AOVs classify
# the pixels: the light seen directly (path E L) over the whole pixel or on
# its edge (E L below 98 % of the brightest pixel's, above 0.1 %), the light seen in a mirror or through glass (E S+ L), caustic
# (the caustic subspace's share of the pixel at least 10 %), and the rest.
# build/noise_split estimates each render's variance per pixel from the
# two seeds' difference and prints, per class, its share of the pixels and
# of the noise and the relative RMSE that would be left without it.  Then,
# for each scene with a reference in scenes/ref/, the seed-1 render's error
# against it split in quadrature: the render's noise, the reference's own
# noise (ref.noise_rel_rmse), and the rest, which is bias: the photon
# part's kernel bias at this many iterations and what the reference shares
# with the hybrid.  The
# runs are counted iterations, not seconds, so a busy machine changes the
# time they take, not their numbers.  NOISE_ALGO=pt or sppm splits that
# algorithm's noise instead; NOISE_ARGS adds options to the two renders
# (e.g. NOISE_ARGS="--fresnel-split 2"), whose seed-1 --stats stay in
# BUILD/noise/SCENE-1.stats (the rays they cost: rays.primary, .bounce,
# .shadow, .photon).
set -e
BUILD=${1:-build}
SIZE=${NOISE_SIZE:-256}
IT=${NOISE_ITERATIONS:-736}
SCENES=${NOISE_SCENES:-cornell shapes ring}
ALGO=${NOISE_ALGO:-hybrid}
ARGS=${NOISE_ARGS:-}
W="$BUILD/noise"
mkdir -p "$W"
get() { sed -n "s/^$1=//p" "$2"; }
# the paper's photons per pixel at SIZE
dep=$(awk -v s="$SIZE" 'BEGIN { printf "%d", 50000 * s * s / (512 * 512) + 0.5 }')
emit=$(awk -v s="$SIZE" 'BEGIN { printf "%d", 400000 * s * s / (512 * 512) + 0.5 }')
: > "$W/errors.md"

printf 'Noise of %s%s at %sx%s, %s iterations, %s stored / %s emitted photons per pass, from seeds 1 and 2 (build/noise_split):\n\n' \
    "$ALGO" "${ARGS:+ $ARGS}" "$SIZE" "$SIZE" "$IT" "$dep" "$emit"
printf '| scene | noise (rel. RMSE) | class | pixels | share of the noise | rel. RMSE without it |\n'
printf '|---|---|---|---|---|---|\n'
for s in $SCENES; do
    for seed in 1 2; do
        # shellcheck disable=SC2086
        "$BUILD/mcpm" --quiet --algo "$ALGO" --size "${SIZE}x$SIZE" --iterations "$IT" --seed "$seed" \
            --photons-deposit "$dep" --photons-emit "$emit" --stats "$W/$s-$seed.stats" $ARGS \
            -o "$W/$s-$seed.pfm" "scenes/$s.scene"
    done
    "$BUILD/mcpm" --quiet --algo pt --size "${SIZE}x$SIZE" --iterations 16 --aov "$W/$s-el.pfm=EL" \
        --aov "$W/$s-sl.pfm=ES+L" --aov "$W/$s-ca.pfm=caustic" -o "$W/$s-pt.pfm" "scenes/$s.scene"
    pt="$W/$s-pt.pfm"
    ref=
    # NOISE_REF=off: no reference (one of another size than the renders')
    [ "${NOISE_REF:-on}" = on ] && [ -f "scenes/ref/$s.pfm" ] && ref="--ref scenes/ref/$s.pfm"
    # shellcheck disable=SC2086
    "$BUILD/noise_split" "$W/$s-1.pfm" "$W/$s-2.pfm" $ref \
        --class "light_edge=$W/$s-el.pfm,max,0.001,0.98" --class "light=$W/$s-el.pfm,max,0.98,inf" \
        --class "light_via_specular=$W/$s-sl.pfm,$pt,0.02,inf" \
        --class "caustic=$W/$s-ca.pfm,$pt,0.1,inf" > "$W/$s.txt"
    total=$(get noise_rel_rmse "$W/$s.txt")
    for c in light_edge light light_via_specular caustic other; do
        printf '| %s | %s | %s | %s | %s | %s |\n' "$s" "$total" "$c" "$(get "$c.pixels" "$W/$s.txt")" \
            "$(get "$c.noise" "$W/$s.txt")" "$(get "$c.without" "$W/$s.txt")"
    done
    if [ -n "$ref" ] && [ -f "scenes/ref/$s.txt" ]; then
        "$BUILD/rmse" "$W/$s-1.pfm" "scenes/ref/$s.pfm" > "$W/$s-err.txt"
        awk -v s="$s" -v e="$(get rel_rmse "$W/$s-err.txt")" -v n="$total" \
            -v f="$(get ref.noise_rel_rmse "scenes/ref/$s.txt")" 'BEGIN {
            r = e * e - n * n - f * f
            printf "| %s | %.4f | %.4f (%.0f %%) | %.4f (%.0f %%) | %.4f (%.0f %%) |\n", s, e,
                n, 100 * n * n / (e * e), f, 100 * f * f / (e * e), (r > 0 ? sqrt(r) : 0),
                100 * (r > 0 ? r : 0) / (e * e) }' >> "$W/errors.md"
    fi
done
printf '\nThe error of seed 1 against scenes/ref/, in quadrature (share of the squared error):\n\n'
printf '| scene | error (rel. RMSE) | its noise | reference noise | the rest: bias |\n|---|---|---|---|---|\n'
cat "$W/errors.md"
