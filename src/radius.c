/* radius.c -- see radius.h. */
#include "radius.h"

void radius_init(struct radius_rule *rr, const struct scene *s, const struct camera *cam,
                 double k)
{
    vec3 lo, hi;
    scene_bounds(s, &lo, &hi);
    rr->cam = cam;
    rr->dist_max = v3_len(v3_max(v3_sub(hi, s->camera.eye), v3_sub(s->camera.eye, lo)));
    rr->k = k;
    rr->r_max = 0.25 * (double)v3_len(v3_sub(hi, lo));
}

real radius_sample(const struct radius_rule *rr, real dist)
{
    if (!(dist < rr->dist_max)) /* also a degenerate (non-finite) beam */
        return rr->dist_max;
    return dist;
}

real radius_typical(real *d, int n)
{
    int i, j;
    for (i = 1; i < n; i++) /* insertion sort: n is RADIUS_SAMPLES at most */
        for (j = i; j > 0 && d[j - 1] > d[j]; j--) {
            real t = d[j];
            d[j] = d[j - 1];
            d[j - 1] = t;
        }
    return (d[(n - 1) / 2] + d[n / 2]) / 2;
}

double radius_initial(const struct radius_rule *rr, double length_sum, double count)
{
    double d = count > 0 ? length_sum / count : 0;
    double r = rr->k * (double)camera_footprint(rr->cam, (real)d);
    if (r > rr->r_max)
        r = rr->r_max;
    return r > 0 ? r : 0;
}
