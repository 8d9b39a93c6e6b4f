/* fuzz_scene.c -- the rendering fuzz target: what the renderer makes of
 * whatever the scene/OBJ/MTL readers accept (docs/verification.md,
 * "Hostile input"; the input format and the harness: fuzz_common.h).
 *
 * Each input is parsed and its scene's invariants checked as in
 * tests/fuzz_reader.c; if it parses, it is rendered at 4x4 pixels for one
 * iteration with each algorithm on small photon budgets, and a pixel that
 * is not finite and >= 0 aborts, so the fuzzer reports it like a crash.
 * That costs milliseconds per input: this target is for the renderer's
 * side of hostile input; tests/fuzz_reader.c, hundreds of times faster,
 * is the one that explores the readers.
 *
 * Unless MCPM_LIBFUZZER is defined, main() replays files
 * (`fuzz_scene FILE...`, `fuzz_scene -b FILE...`; fuzz_common.h) and says
 * "rendered" for each input that rendered with every algorithm.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "fuzz_common.h"
#include "render.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* One iteration of `algo` at the scene's (4x4) size; 0, or -1 with e.
 * Adds the samples and photons the renderer dropped as non-finite to
 * *nonfinite (not a crash, but what a number that renders wrongly looks
 * like; main() prints it). */
static int fuzz_render_one(const struct scene *s, enum render_algo algo, uint64_t *nonfinite,
                           struct err *e)
{
    struct render r;
    struct render_opts o;
    int i, rc;
    render_opts_default(&o);
    o.algo = algo;
    o.spp = 1;
    o.threads = 1;
    o.photons_deposit = 64;
    o.photons_emit = 256;
    rc = render_init(&r, s, &o, e);
    if (rc == 0)
        rc = render_iterate(&r, e);
    for (i = 0; rc == 0 && i < 3 * r.image.w * r.image.h; i++) {
        double v = (double)r.image.rgb[i];
        if (!(isfinite(v) && v >= 0))
            fuzz_fail(render_algo_name(algo), "pixel not finite and >= 0");
    }
    if (rc == 0)
        *nonfinite += r.counters.pt.nonfinite + r.counters.photons_nonfinite;
    render_free(&r);
    return rc;
}

/* The whole run of one input (a fuzz_run_fn). */
static enum fuzz_result fuzz_scene_run(const uint8_t *data, size_t size, const char *dflt,
                                       char *note, size_t cap, struct err *e)
{
    static const enum render_algo algos[] = {RENDER_HYBRID, RENDER_PT, RENDER_SPPM};
    struct fuzz_input in;
    struct scene s;
    enum fuzz_result res = FUZZ_ACCEPTED;
    uint64_t nonfinite = 0;
    size_t a;
    if (fuzz_input_open(&in, data, size, dflt))
        return FUZZ_SKIPPED;
    if (fuzz_parse_checked(&in, &s, e)) {
        res = FUZZ_REFUSED;
    } else {
        s.width = s.height = 4;
        for (a = 0; a < sizeof algos / sizeof algos[0] && res == FUZZ_ACCEPTED; a++)
            if (fuzz_render_one(&s, algos[a], &nonfinite, e))
                res = FUZZ_LATE_ERROR;
    }
    scene_free(&s);
    fuzz_input_close(&in);
    if (res == FUZZ_ACCEPTED && nonfinite)
        snprintf(note, cap, "%llu non-finite samples or photons dropped",
                 (unsigned long long)nonfinite);
    return res;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct err e;
    char note[128];
    fuzz_scene_run(data, size, "main.scene", note, sizeof note, &e);
    return 0;
}

#ifndef MCPM_LIBFUZZER
int main(int argc, char **argv)
{
    return fuzz_main(argc, argv, "fuzz_scene", "rendered", fuzz_scene_run);
}
#endif
