#!/bin/sh
# tools/results/results_doc.sh -- writes docs/results.md to stdout from what
# tools/results/results.sh left in BUILD/results and docs/results/ (it exports the
# settings):  sh tools/results/results_doc.sh BUILD START LOAD_BEFORE LOAD_AFTER
# The hand-written reading, docs/results/reading.md, is included as it is:
# it says which run it was written for.
set -e
BUILD=$1
W="$BUILD/results"
START=$2
get() { sed -n "s/^$1=//p" "$2"; }

header() {
    # RESULTS_COMMIT names the commit of an exported tree (no .git there).
    commit=${RESULTS_COMMIT:-$(git describe --always --dirty 2>/dev/null || echo unknown)}
    cpu=$(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo 2>/dev/null | head -n 1)
    printf '# Results: what accuracy costs in time\n\n'
    if [ -n "$QUICK" ]; then
        printf '> **Quick pass** (`RESULTS_QUICK=1`): %s s runs and a %s s sweep, to\n' "$T" "$SWEEP_T"
        printf '> check the pipeline. Its numbers are far from the paper'"'"'s scale; `make\n'
        printf '> results` without it runs %s s per run.\n\n' 60
    fi
    if [ -n "${RESULTS_BASE:-}" ]; then
        # RESULTS_ALGOS=auto (results.sh): the first line names the run of
        # the other algorithms, which results.sh reads back from it
        printf 'Written by `make results` (tools/results/results.sh) on %s.\n' "$RESULTS_BASE"
        printf 'Its `auto` runs (column, line and sweep rows) again, alone, after a change to\n'
        printf '`--balance auto`: `RESULTS_ALGOS=auto make results` on %s, commit `%s`\n' "$START" "$commit"
        printf '(the load and CPU share below are that run'"'"'s).\n'
    else
        printf 'Written by `make results` (tools/results/results.sh) on %s, commit `%s`.\n' "$START" "$commit"
    fi
    printf 'Machine: %s, %s cores (`getconf`), %s; %s.\n' "${cpu:-unknown CPU}" \
        "$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo '?')" "$(uname -sm)" \
        "$("${CC:-cc}" --version 2>/dev/null | head -n 1)"
    printf 'Load average (1, 5, 15 min) before: %s, after: %s. The machine is\n' "$3" "$4"
    printf 'shared: read ratios between algorithms run in the same session, not seconds.\n'
    printf 'CPU share the runs got (1 = both cores all the time): %s.\n\n' "$5"
    printf 'Every run: %s, all cores, %s seeds per algorithm (median, with min-max),\n' "$SIZE" "$RUNS"
    printf '%s s per run, the paper'"'"'s photons per pixel (photon scale %s: %s stored /\n' \
        "$T" "$PSCALE" "12,500"
    printf '100,000 emitted per pass), 2 spp per iteration, alpha 0.7. Error = RMSE over\n'
    printf 'pixels and channels against the reference in `scenes/ref/`, divided by the\n'
    printf 'reference'"'"'s mean (relative RMSE).\n\n'
}

ttt() {
    printf '## Time to a target error\n\n'
    printf 'Seconds until the relative RMSE first reaches each target, interpolated on\n'
    printf 'each run'"'"'s log-log curve between checkpoints: median over seeds (min - max).\n'
    printf '`> t`: not reached in the run of t seconds; `≤ t`: that seed (or the\n'
    printf 'median'"'"'s) was already there at its first checkpoint, so t is a bound.\n'
    printf 'Targets below twice the reference'"'"'s own noise are left out (the reference\n'
    printf 'cannot resolve them). Speed-up = seconds of the faster of pt and sppm /\n'
    printf 'seconds of the hybrid. *auto* is the hybrid under `--balance auto`\n'
    printf '(src/balance.h), which starts from the same balance and chooses its own\n'
    printf 'from the iteration %s on.\n\n' 8
    printf '| scene | target | pt (s) | sppm (s) | hybrid (s) | hybrid speed-up | auto (s) | auto speed-up |\n'
    printf '|---|---|---|---|---|---|---|---|\n'
    cat "$W/ttt.md"
    printf '\n'
}

# One sentence per scene on the target (hybrid <= 0.5 x the better
# baseline), from plot's row: the verdict is its last cell, so the table
# and the sentence cannot disagree.
verdicts() {
    awk -F'|' '{
        for (i = 2; i <= NF; i++) gsub(/^ +| +$/, "", $i)
        s = $2; fl = $7; bias = $8; best = $9; r = $10; c = $11; lo = $12; w = $13; v = $14
        if (c == "nan" && v ~ /^yes/)
            printf "- **%s: met as measured**, hybrid / %s = %s, but the hybrid'"'"'s error is within twice the reference noise (%s): this reference cannot say more.\n", s, best, r, fl
        else if (v == "yes")
            printf "- **%s: met**, hybrid / %s = %s, and %s in the worst case the reference allows (its noise removed, its bias bound %s counted against the hybrid).\n", s, best, r, w, bias
        else if (v ~ /^yes/)
            printf "- **%s: met as measured**, hybrid / %s = %s (%s with the reference noise removed), but not beyond doubt: the worst case the reference allows (its shared-bias bound %s counted against the hybrid) is %s.\n", s, best, r, c, bias, w
        else if (c == "nan")
            printf "- **%s: not met as measured**, hybrid / %s = %s, but the hybrid'"'"'s error is within twice the reference noise (%s): this reference cannot tell.\n", s, best, r, fl
        else if (v ~ /reach/)
            printf "- **%s: not met as measured**, hybrid / %s = %s (%s with the reference noise removed); the best case the reference allows (its bias bound %s counted for the hybrid) is %s, so a better reference could still show it met.\n", s, best, r, c, bias, lo
        else
            printf "- **%s: not met**, hybrid / %s = %s (%s with the reference noise removed), and %s even in the best case the reference allows: the miss is the hybrid'"'"'s, not the reference'"'"'s.\n", s, best, r, c, lo
    }' "$W/final.md"
    # auto's line per scene: its ratio to the better baseline and to the
    # fixed balance, from the same row's last four cells
    awk -F'|' 'NF >= 19 {
        for (i = 2; i <= NF; i++) gsub(/^ +| +$/, "", $i)
        if ($17 == "nan")
            printf "- **%s under `--balance auto`**: auto / %s = %s as measured, auto / hybrid = %s; auto'"'"'s error is within twice the reference noise (%s), so this reference cannot resolve more.\n", $2, $9, $16, $18, $7
        else
            printf "- **%s under `--balance auto`**: auto / %s = %s (%s with the reference noise removed), auto / hybrid = %s.\n", $2, $9, $16, $17, $18
    }' "$W/final.md"
}

equal_time() {
    printf '## Equal time: the target this project holds itself to\n\n'
    printf 'On each paper scene at 256x256 and 60 s, the hybrid'"'"'s relative RMSE is\n'
    printf 'to be at most half that of the better of pt and sppm. Medians of the seeds\n'
    printf 'at the last checkpoint (%s s here). Three readings of the ratio hybrid /\n' "$T"
    printf 'better: *measured*; *noise removed*, with the reference'"'"'s own noise f\n'
    printf 'taken out of each error in quadrature (E[measured^2] = error^2 + f^2 for an\n'
    printf 'independent reference); *worst case*, which also counts the bias b the\n'
    printf 'reference may share with the hybrid (where its tiles come from the\n'
    printf 'hybrid; b is the upper bound at two standard errors, tools/results/refcombine.c)\n'
    printf 'against it, (x_hybrid + b) / (x_better - b), x the noise-removed errors;\n'
    printf 'and *best case*, the same bias counted for it, (x_hybrid - b) / (x_better\n'
    printf '+ b) (the triangle inequality on the bias bounds every run'"'"'s true error\n'
    printf 'by x - b and x + b; tools/results/results_lib.h, rl_equal_time). Where the\n'
    printf 'hybrid'"'"'s error is below twice the reference noise they are not computed.\n\n'
    printf 'The last four columns are auto'"'"'s (the hybrid under `--balance auto`):\n'
    printf 'its error, its ratio to the same better baseline as measured and with the\n'
    printf 'reference noise removed, and auto / hybrid (below 1: auto'"'"'s balance won).\n\n'
    printf '| scene | seconds | pt | sppm | hybrid | reference noise | shared bias bound | better | measured | noise removed | best case | worst case | target met | auto | auto / better | auto, noise removed | auto / hybrid |\n'
    printf '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
    cat "$W/final.md"
    printf '\n'
    verdicts
    printf '\n'
}

fig3() {
    printf '## The paper'"'"'s Fig. 3: relative RMSE against time\n\n'
    printf 'Median over the seeds per checkpoint; the dashed line is the reference'"'"'s\n'
    printf 'own noise; the fourth line is the hybrid under `--balance auto`. Raw\n'
    printf 'numbers: `docs/results/SCENE.csv`, one line per run and checkpoint (the\n'
    printf 'seconds are those actually elapsed).\n\n'
    for s in $SCENES; do
        printf '![%s](results/%s.svg)\n\n' "$s" "$s"
    done
    printf 'Slopes: least squares of log error on log time over the converged part\n'
    printf '(checkpoints with at least 8 iterations and an error at least twice the\n'
    printf 'reference noise), fitted to the error with the reference noise taken out in\n'
    printf 'quadrature, with the standard error of the fit. Theory: PT'"'"'s RMSE falls\n'
    printf 'like t^-1/2. For SPPM with alpha = 0.7 the radius shrinks like R^2 ~\n'
    printf 'i^(alpha-1); the noise falls like i^(-alpha/2) = i^-0.35 and the bias\n'
    printf 'inside smooth regions like R^2, i^-0.30 [Knaus & Zwicker 2011], but at the\n'
    printf 'edges of surfaces the bias is first order in R, i^-0.15\n'
    printf '([edge-bias.md](edge-bias.md)), and it is the last to vanish. The hybrid is\n'
    printf 'PT plus a caustic SPPM estimate: -0.5 while PT'"'"'s noise dominates, then\n'
    printf 'the photon part'"'"'s rates. A fitted slope steeper than -0.5 means the\n'
    printf 'error is falling towards something the reference shares (the bias of its\n'
    printf 'hybrid tiles), not towards the truth.\n\n'
    printf '| scene | algorithm | fitted slope | points (time range) | theory |\n'
    printf '|---|---|---|---|---|\n'
    cat "$W/slopes.md"
    printf '\n'
}

pictures() {
    printf '## Pictures at equal time\n\n'
    printf 'Each algorithm'"'"'s image after %s s (its first seed), a caustic region and\n' "$T"
    printf 'a region with little caustic light, 48x48 pixels shown 3x (nearest\n'
    printf 'neighbour, so the noise is visible), and the per-pixel error map of the whole\n'
    printf 'image, |image - reference| / reference on the channel mean (the reference\n'
    printf 'floored at 1 %% of its mean where it is black), with the two regions outlined:\n\n'
    printf '![colour bar](results/colorbar.svg)\n\n'
    for s in $SCENES; do
        set -- $(rects_names "$s")
        printf '### %s\n\n' "$s"
        printf '| | %s | %s | error map |\n|---|---|---|---|\n' "$1" "$2"
        printf '| reference | ![](results/%s-ref-%s.png) | ![](results/%s-ref-%s.png) | |\n' \
            "$s" "$1" "$s" "$2"
        for a in pt sppm hybrid; do
            printf '| %s | ![](results/%s-%s-%s.png) | ![](results/%s-%s-%s.png) | ![](results/%s-%s-err.png) |\n' \
                "$a" "$s" "$a" "$1" "$s" "$a" "$2" "$s" "$a"
        done
        printf '\nRelative RMSE of these images inside each region (RMSE / the\n'
        printf 'reference'"'"'s mean there) and over the whole image, as measured: the\n'
        printf 'reference'"'"'s own noise in the region is not taken out, and a small\n'
        printf 'region of bright caustic holds more of it than the whole image does.\n\n'
        printf '| algorithm | %s | %s | whole image |\n|---|---|---|---|\n' "$1" "$2"
        grep -v '^| ref |' "$W/$s-regions.md"
        printf '\n'
    done
}

rects_names() {
    case $1 in
    cornell | ring | shapes) echo "caustic noncaustic" ;;
    *) echo "all all" ;;
    esac
}

# The sweep table of one scene: spp down, photons across, best in bold;
# then the --balance auto run's line.
sweep_table() {
    awk -v spps="$SWEEP_SPP" -v ps="$SWEEP_PSCALE" '
        $6 == "auto" { auto = sprintf("%.4f (%d it., %.3g s), starting from %s spp and %d stored / %d emitted", $3, $4, $5, $1, 50000 * $2 + 0.5, 400000 * $2 + 0.5); next }
        { e[$1 " " $2] = $3; it[$1 " " $2] = $4; sec[$1 " " $2] = $5
          if (best == "" || $3 < best) { best = $3; bk = $1 " " $2 } }
        END {
            ns = split(spps, S, " "); np = split(ps, P, " ")
            printf "| spp \\ photons per pass |"
            for (j = 1; j <= np; j++)
                printf " %d stored / %d emitted |", 50000 * P[j] + 0.5, 400000 * P[j] + 0.5
            printf "\n|---|"
            for (j = 1; j <= np; j++) printf "---|"
            printf "\n"
            for (i = 1; i <= ns; i++) {
                printf "| %s |", S[i]
                for (j = 1; j <= np; j++) {
                    k = S[i] " " P[j]
                    if (k == bk) printf " **%.4f** (%d it., %.3g s) |", e[k], it[k], sec[k]
                    else printf " %.4f (%d it., %.3g s) |", e[k], it[k], sec[k]
                }
                printf "\n"
            }
            if (auto != "") printf "\n`--balance auto`: %s.\n", auto
        }' "$W/$1-sweep.txt"
}

sweep() {
    printf '## Balance: eye samples against photons per iteration\n\n'
    printf 'The hybrid'"'"'s relative RMSE after %s s for each balance, one run each\n' "$SWEEP_T"
    printf '(seed 2000), iterations and the seconds actually elapsed in brackets (an\n'
    printf 'iteration is not cut short); the best of each scene in bold. The\n'
    printf 'middle column is the paper'"'"'s photons per pixel, 2 spp mcpm'"'"'s default.\n'
    printf 'One run per cell: differences of a few per cent are within run-to-run noise.\n\n'
    for s in $SCENES; do
        printf '### %s\n\n' "$s"
        sweep_table "$s"
        printf '\n'
    done
}

references() {
    printf '## The references\n\n'
    printf 'From `scenes/ref/` (tools/results/refs.sh; [scenes/ref/README.md](../scenes/ref/README.md)\n'
    printf 'has the commands). Relative RMSE throughout: between the two halves of each\n'
    printf 'estimator; the reference'"'"'s own noise, which is the floor of the plots;\n'
    printf 'PT'"'"'s mean against the hybrid'"'"'s, what their noise alone would give, and\n'
    printf 'the excess in quadrature (an estimate of the bias between them); the part\n'
    printf 'of that bias in the tiles the reference took from the hybrid, which the\n'
    printf 'reference shares with it. Bounds: at two standard errors over the tiles.\n\n'
    printf '| scene | s per half | PT halves | hybrid halves | reference noise | PT vs hybrid | from noise alone | excess (bound) | shared bias (bound) | tiles from the hybrid |\n'
    printf '|---|---|---|---|---|---|---|---|---|---|\n'
    for s in $SCENES; do
        f="scenes/ref/$s.txt"
        printf '| %s | %s | %s | %s | %s | %s | %s | %s (%s) | %s (%s) | %s of %s |\n' "$s" \
            "$(get seconds_per_half "$f")" "$(get pt.halves_rel_rmse "$f")" \
            "$(get hybrid.halves_rel_rmse "$f")" "$(get ref.noise_rel_rmse "$f")" \
            "$(get pt_hybrid.rel_rmse "$f")" "$(get pt_hybrid.expected_from_noise "$f")" \
            "$(get pt_hybrid.excess_rel_rmse "$f")" "$(get pt_hybrid.excess_upper "$f")" \
            "$(get ref.shared_bias_rel_rmse "$f")" "$(get ref.shared_bias_upper "$f")" \
            "$(get tiles.hybrid "$f")" "$(get tiles.total "$f")"
    done
    printf '\n'
}

header "$@"
ttt
equal_time
fig3
pictures
sweep
references
if [ -f docs/results/reading.md ]; then
    cat docs/results/reading.md
fi
