/* bars.c -- see bars.h.
 *
 * Layout: every array is indexed by pixel, 3 doubles a pixel (one per
 * channel) except ext (BARS_EXT: the largest iteration means, the
 * smallest, then the weight of each: bars.h) and work (BARS_WORK: the steady part summed over the channels, v_rep,
 * the three spikes).  The hooks add into the sums only; bars_variance
 * reads them in two parallel passes over bands of BARS_ROWS rows, the
 * second (the window) reading what the first wrote around the pixel. */
#include <stdlib.h>
#include <string.h>

#include "bars.h"

#define BARS_ROWS 16

int bars_init(struct bars *b, size_t np, int photons, struct err *e)
{
    memset(b, 0, sizeof *b);
    b->np = np;
    b->spp_ref = 1; /* any unit is right; --spp keeps one spp's sums exact (bars.h) */
    b->sum2 = calloc(3 * np + 1, sizeof(double));
    b->rep = calloc(3 * np + 1, sizeof(double));
    b->ext = calloc(BARS_EXT * np + 1, sizeof(double));
    b->work = calloc(BARS_WORK * np + 1, sizeof(double));
    if (!b->sum2 || !b->rep || !b->ext || !b->work)
        return err_oom(e, NULL, 0, "the error bars",
                       ((6 + BARS_EXT + BARS_WORK) * np + 4) * sizeof(double));
    if (photons) {
        b->z2 = calloc(3 * np + 1, sizeof(double));
        b->nz = calloc(3 * np + 1, sizeof(double));
        b->zrep = calloc(3 * np + 1, sizeof(double));
        b->zs = calloc(3 * np + 1, sizeof(double));
        if (!b->z2 || !b->nz || !b->zrep || !b->zs)
            return err_oom(e, NULL, 0, "the photon error bars", 12 * np * sizeof(double));
    }
    return 0;
}

void bars_free(struct bars *b)
{
    free(b->sum2);
    free(b->rep);
    free(b->ext);
    free(b->work);
    free(b->z2);
    free(b->nz);
    free(b->zrep);
    free(b->zs);
    memset(b, 0, sizeof *b);
}

size_t bars_memory_bytes(const struct bars *b)
{
    size_t pt = b->sum2 ? ((6 + BARS_EXT + BARS_WORK) * b->np + 4) * sizeof(double) : 0;
    return pt + (b->z2 ? 4 * (3 * b->np + 1) * sizeof(double) : 0);
}

/* The largest (ext[0]) and smallest (ext[3]) iteration mean x so far,
 * with their weights w (ext[6], ext[9]): the error bars tell rare bright
 * paths from steady noise by them. */
static void ext_update(double *ext, double x, double w, int first)
{
    if (first || x > ext[0]) {
        ext[0] = x;
        ext[6] = w;
    }
    if (first || x < ext[3]) {
        ext[3] = x;
        ext[9] = w;
    }
}

void bars_add_pt(void *ctx, int iteration, int spp, size_t pix, const double d[3])
{
    struct bars *b = ctx;
    double w = (double)spp / (double)b->spp_ref; /* 1 at --spp: the sums are today's */
    int k;
    for (k = 0; k < 3; k++) { /* d^2 / w: the weighted spread gives the error bar (bars.h) */
        b->sum2[3 * pix + k] += d[k] * d[k] / w;
        if (iteration % PT_REPLICATES == 0) /* replicate 0's own sum: the other is sum minus it */
            b->rep[3 * pix + k] += d[k];
        ext_update(b->ext + BARS_EXT * pix + k, d[k] / w, w, iteration == b->first_iteration);
    }
}

void bars_photon_pass(struct bars *b, int iteration, double emitted)
{
    b->n2 += emitted * emitted;
    b->pass_rep0 = iteration % PT_REPLICATES == 0;
    if (b->pass_rep0)
        b->emitted_rep += emitted;
    b->passes++;
}

/* This pass's z = Phi / (pi R^2) into the sums (bars_photon_variance,
 * bars_photon_replicates; bars_photon_pass has counted the pass), and
 * its photon noise into zs (bars_photon_shot): the n photons emitted
 * are independent, each adding a term t to Phi (0 for most), so
 * Var(Phi | the hitpoint) = n Var(t), estimated without bias by
 * (sum t^2 - Phi^2 / n) n / (n - 1). */
void bars_add_photons(void *ctx, size_t pix, const double phi[3], const double phi2[3],
                      double emitted, double R2)
{
    struct bars *b = ctx;
    int c;
    for (c = 0; c < 3; c++) {
        double z = phi[c] / (MCPM_PI * R2);
        double s = emitted > 1 ? (phi2[c] - phi[c] * phi[c] / emitted) * emitted / (emitted - 1) : 0;
        b->zs[3 * pix + c] += (s > 0 ? s : 0) / (MCPM_PI * R2 * MCPM_PI * R2);
        b->z2[3 * pix + c] += z * z;
        b->nz[3 * pix + c] += emitted * z;
        if (b->pass_rep0)
            b->zrep[3 * pix + c] += z;
    }
}

double bars_photon_replicates(const struct bars *b, const struct sppm_state *sppm, size_t i,
                              double c0[3], double c1[3])
{
    double L[3], e1 = sppm->emitted - b->emitted_rep;
    int c;
    sppm_radiance(&sppm->px[i], sppm->emitted, L);
    for (c = 0; c < 3; c++) { /* sum z over all passes = L_c N_e (Eq. 5) */
        double z = b->zrep[3 * i + c];
        c0[c] = b->emitted_rep > 0 ? z / b->emitted_rep : 0;
        c1[c] = e1 > 0 ? (L[c] * sppm->emitted - z) / e1 : 0;
    }
    return sppm->emitted > 0 ? b->emitted_rep / sppm->emitted : 0;
}

void bars_photon_variance(const struct bars *b, const struct sppm_state *sppm, size_t i,
                          double out[3])
{
    double L[3], N = (double)b->passes;
    int c;
    sppm_radiance(&sppm->px[i], sppm->emitted, L);
    for (c = 0; c < 3; c++) {
        double s = b->z2[3 * i + c] - 2 * L[c] * b->nz[3 * i + c] + L[c] * L[c] * b->n2;
        out[c] = N < 2 || !(sppm->emitted > 0) ? (double)INFINITY
                                              : N / (N - 1) * (s > 0 ? s : 0) / (sppm->emitted * sppm->emitted);
    }
}

void bars_photon_shot(const struct bars *b, const struct sppm_state *sppm, size_t i, double out[3])
{
    double ne2 = sppm->emitted * sppm->emitted;
    int c;
    for (c = 0; c < 3; c++)
        out[c] = ne2 > 0 ? b->zs[3 * i + c] / ne2 : 0;
}

/* One bars_variance job: a band of BARS_ROWS rows of pass `phase`. */
struct bars_job {
    int phase;
    struct img *out;
    const double *pt_sum;
    const struct sppm_state *ppm;
    const struct bars *b;
    int n;
    double ne, ne0, ne1; /* the samples, all and per replicate, over spp_ref */
};

/* One channel of the PT part of v_iid, split in two: the spread of the
 * iterations without the one farthest from their mean (*vord), and what
 * that one iteration adds (*spike).  In units of spp_ref samples:
 * iteration i of weight w_i has mean x_i = d_i / w_i, the n iterations
 * weigh W = ne together, and their weighted sum of squares about the
 * mean m is ss = sum2 - sum^2 / W.  Leaving out a point of weight w at
 * distance e from m lowers ss by e^2 w W / (W - w) (e^2 n / (n - 1) at
 * equal weights); the farthest point has w e^2 >= ss / n for some
 * weights only, so *spike is clamped at 0.  Steady noise puts a small
 * share in the spike; a rare bright path, seen in one iteration, puts
 * nearly all of it there.  With n = 2 there is no split. */
static void spike_split(double sum, double sum2, const double *ext, const struct bars_job *j,
                        double *vord, double *spike)
{
    double dn = (double)j->n, W = j->ne, m = sum / W, ss = sum2 - sum * sum / W;
    int hi = ext[0] - m > m - ext[3];
    double e = hi ? ext[0] - m : m - ext[3], w = hi ? ext[6] : ext[9];
    double sr = (double)j->b->spp_ref, scale = sr * sr * W, rest = ss - e * e * w * W / (W - w);
    double viid = (ss > 0 ? ss : 0) / (scale * (dn - 1));
    *vord = j->n < 3 ? viid : (rest > 0 ? rest : 0) / (scale * (dn - 2));
    *vord = *vord < viid ? *vord : viid;
    *spike = viid - *vord;
}

/* Pixel i's variance estimates (bars.h): per channel v_iid as its
 * steady part vord (with the photons' bars_photon_variance) and its largest
 * iteration's spike (spike_split), and v_rep summed over the channels.
 * Each part's replicate difference is weighted by its own shares,
 * sqrt(w_0 w_1) for PT (eye samples, S_r / S) and sqrt(u_0 u_1) for the
 * photons (photons emitted, which is how the image weights them): with
 * unequal shares, E[w_0 w_1 (PT_0 - PT_1)^2] = Var(w_0 PT_0 + w_1 PT_1)
 * when Var(PT_r) ~ 1 / S_r, and the same for the photon part.  Where the
 * shares differ it is slightly too large where the positions are
 * stratified (Var(PT_r) falls faster than 1 / S_r). */
static void pixel_bars(const struct bars_job *j, size_t i, double vord[3], double spike[3],
                       double *vrep)
{
    const double *sum = j->pt_sum;
    const struct bars *b = j->b;
    double n0 = j->ne0, n1 = j->ne1, sr = (double)b->spp_ref;
    double d[3], wpt = sqrt(n0 * n1) / j->ne;
    int c;
    for (c = 0; c < 3; c++) {
        size_t k = 3 * i + (size_t)c;
        spike_split(sum[k], b->sum2[k], b->ext + BARS_EXT * i + c, j, &vord[c], &spike[c]);
        d[c] = wpt * (b->rep[k] / (sr * n0) - (sum[k] - b->rep[k]) / (sr * n1));
    }
    if (j->ppm) {
        double vc[3], c0[3], c1[3], u0 = bars_photon_replicates(b, j->ppm, i, c0, c1);
        bars_photon_variance(b, j->ppm, i, vc);
        for (c = 0; c < 3; c++) {
            vord[c] += vc[c];
            d[c] += sqrt(u0 * (1 - u0)) * (c0[c] - c1[c]);
        }
    }
    *vrep = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

/* The window around pixel (x, y), over the pixels whose steady part
 * (all channels) is within BARS_SIMILAR times this one's: kappa = sum
 * of v_rep over sum of v_iid, and the mean spike per channel into
 * spike[3].  A plain window let the light's rim (v_iid large, kappa ~
 * 0.3: its variance is where in the pixel the rim falls, which the
 * sequence stratifies) set kappa for the dim ceiling beside it, whose
 * error bars came out far too small (docs/error-bars.md, "4. The error
 * bar").  Comparing the steady parts, not
 * v_iid, keeps a pixel that saw a rare path in the window of its
 * neighbours that did not. */
static double window_kappa(const double *work, int w, int h, int x, int y, double spike[3])
{
    int i, j, c, r = BARS_WINDOW / 2;
    double si = 0, sr = 0, cnt = 0, me = work[BARS_WORK * ((size_t)y * (size_t)w + (size_t)x)];
    spike[0] = spike[1] = spike[2] = 0;
    for (j = y - r; j <= y + r; j++)
        for (i = x - r; i <= x + r; i++)
            if (i >= 0 && i < w && j >= 0 && j < h) {
                const double *q = work + BARS_WORK * ((size_t)j * (size_t)w + (size_t)i);
                if (q[0] > me * BARS_SIMILAR || q[0] * BARS_SIMILAR < me)
                    continue;
                si += q[0] + q[2] + q[3] + q[4];
                sr += q[1];
                for (c = 0; c < 3; c++)
                    spike[c] += q[2 + c];
                cnt += 1;
            }
    for (c = 0; c < 3; c++)
        spike[c] = cnt > 0 ? spike[c] / cnt : 0;
    return si > 0 ? sr / si : 0;
}

/* Pass 1: the steady part into out; it, v_rep and the spikes into the
 * work buffer (BARS_WORK per pixel). */
static void variance_pixel(const struct bars_job *j, size_t i)
{
    double v[3], sp[3], vrep, *wk = j->b->work + BARS_WORK * i;
    int c;
    pixel_bars(j, i, v, sp, &vrep);
    for (c = 0; c < 3; c++)
        j->out->rgb[3 * i + c] = (float)v[c];
    if (!isfinite(v[0] + v[1] + v[2] + sp[0] + sp[1] + sp[2] + vrep)) /* unknown: not in windows */
        v[0] = v[1] = v[2] = sp[0] = sp[1] = sp[2] = vrep = 0;
    wk[0] = v[0] + v[1] + v[2];
    wk[1] = vrep;
    for (c = 0; c < 3; c++)
        wk[2 + c] = sp[c];
}

/* Pass 2: (steady part + the window's mean spike) times kappa, every
 * channel negated where the pixel's own spike exceeds BARS_UNTRUSTED
 * times that sum (bars.h). */
static void kappa_pixel(const struct bars_job *j, int x, int y)
{
    struct img *out = j->out;
    size_t i = (size_t)y * (size_t)out->w + (size_t)x;
    const double *own = j->b->work + BARS_WORK * i;
    double sp[3], k = window_kappa(j->b->work, out->w, out->h, x, y, sp), v[3];
    int c, rare = own[2] + own[3] + own[4] > BARS_UNTRUSTED * (own[0] + sp[0] + sp[1] + sp[2]);
    for (c = 0; c < 3; c++) {
        v[c] = ((double)out->rgb[3 * i + c] + sp[c]) * k;
        out->rgb[3 * i + c] = !isfinite(v[c]) ? (float)INFINITY : rare ? -(float)v[c] : (float)v[c];
    }
}

static void bars_band_job(void *ctx, int job, int worker)
{
    const struct bars_job *j = ctx;
    int x, y, w = j->out->w, y1 = (job + 1) * BARS_ROWS;
    (void)worker;
    if (y1 > j->out->h)
        y1 = j->out->h;
    for (y = job * BARS_ROWS; y < y1; y++)
        for (x = 0; x < w; x++) {
            if (j->phase == 1)
                variance_pixel(j, (size_t)y * (size_t)w + (size_t)x);
            else
                kappa_pixel(j, x, y);
        }
}

static void bars_run_bands(struct bars_job *j, int phase, struct sched *pool)
{
    j->phase = phase;
    sched_for(pool, (j->out->h + BARS_ROWS - 1) / BARS_ROWS, bars_band_job, j);
}

long bars_variance(struct img *out, const double *pt_sum, struct bars *b, int n,
                   const double samples[PT_REPLICATES], const struct sppm_state *ppm,
                   struct sched *pool)
{
    struct bars_job j;
    size_t i, np = (size_t)out->w * (size_t)out->h;
    b->untrusted = 0;
    if (n < 2) { /* unknown */
        for (i = 0; i < 3 * np; i++)
            out->rgb[i] = (float)INFINITY;
        return 0;
    }
    memset(&j, 0, sizeof j);
    j.out = out;
    j.pt_sum = pt_sum;
    j.ppm = ppm;
    j.b = b;
    j.n = n;
    j.ne0 = samples[0] / (double)b->spp_ref;
    j.ne1 = samples[1] / (double)b->spp_ref;
    j.ne = (samples[0] + samples[1]) / (double)b->spp_ref;
    bars_run_bands(&j, 1, pool);
    bars_run_bands(&j, 2, pool);
    for (i = 0; i < np; i++)
        b->untrusted += signbit(out->rgb[3 * i]) ? 1 : 0;
    return b->untrusted;
}

void bars_parts(const struct bars *b, const double *pt_sum, int n,
                const double samples[PT_REPLICATES], const struct sppm_state *ppm, double *v_pt,
                double *v_ph, double *v_shot)
{
    double sr = (double)b->spp_ref, n0 = samples[0] / sr, n1 = samples[1] / sr;
    double wpt = sqrt(n0 * n1) / (n0 + n1);
    size_t i;
    int c;
    *v_pt = *v_ph = *v_shot = 0;
    if (n < 2 || !(n0 > 0) || !(n1 > 0))
        return;
    for (i = 0; i < b->np; i++) {
        double vc[3];
        for (c = 0; c < 3; c++) { /* the PT part's own replicate difference (pixel_bars) */
            size_t k = 3 * i + (size_t)c;
            double d = wpt * (b->rep[k] / (sr * n0) - (pt_sum[k] - b->rep[k]) / (sr * n1));
            *v_pt += d * d;
        }
        if (!ppm || !b->z2)
            continue;
        bars_photon_variance(b, ppm, i, vc);
        if (!isfinite(vc[0] + vc[1] + vc[2]))
            continue;
        *v_ph += vc[0] + vc[1] + vc[2];
        bars_photon_shot(b, ppm, i, vc);
        *v_shot += vc[0] + vc[1] + vc[2];
    }
}
