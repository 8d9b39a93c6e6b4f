/* cli.c -- see cli.h.
 *
 * Number options are one table (num_opts: name, kind, range, target), so
 * every number is read by one function and every range message has one
 * form; word options (paths, expressions, sizes) are parsed by
 * parse_word_opt.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "lex.h"
#include "sys.h"

static const char usage_text[] =
    "usage: mcpm [options] SCENE\n"
    "Render SCENE progressively: hybrid path tracing + progressive photon mapping.\n"
    "\n"
    "  -o FILE               output image, by extension .png .ppm .pfm or prefix png: ppm: pfm:\n"
    "                        (default mcpm.png); one output may be - (stdout): -o pfm:-\n"
    "  --algo A              hybrid (default): PT for noncaustic paths, photons for caustics\n"
    "                        pt: unbiased path tracing of every path\n"
    "                        sppm: stochastic progressive photon mapping (Hachisuka 2009)\n"
    "  --iterations N        number of iterations (default 32 unless --time is given)\n"
    "  --time SECONDS        stop starting iterations after this wall time\n"
    "  --target-error E      stop after the first iteration whose estimated relative RMSE\n"
    "                        (the --variance error bars: docs/error-bars.md) is at most E,\n"
    "                        e.g. 0.01; --time and --iterations stay caps (none by default)\n"
    "  --target-region X0,Y0,X1,Y1  estimate the error over pixels X0<=x<X1, Y0<=y<Y1 only\n"
    "  --balance fixed|auto  spp and photons per pass: the fixed --spp and --photons-*\n"
    "                        (default), or auto, chosen from each part's variance and rays\n"
    "                        after 8, 16, 32... iterations: photons 0.25x to 8x the fixed\n"
    "                        budget, then spp 1 to 16x --spp (docs/results.md)\n"
    "  --checkpoint FILE     save the render's state (at the end and every\n"
    "                        --checkpoint-every S seconds, default 600); --resume FILE goes on\n"
    "  --iterations-range A:B  render iterations A..B-1 as a slice (--checkpoint FILE;\n"
    "                        --radius-schedule global; not with --balance auto or\n"
    "                        --target-error); build/merge joins slices (docs/farm.md)\n"
    "  --spp K               eye samples per pixel per iteration (default 2)\n"
    "  --threads N           worker threads (default: all cores; 1 = single thread)\n"
    "  --seed N              random seed (default 1); image = f(scene, seed, iterations)\n"
    "  --size WxH            override the scene's image size\n"
    "  --camera EYE,LOOK,UP,FOV  override the scene's camera (or the default one that frames\n"
    "                        a scene without a camera): 10 numbers, as a camera line\n"
    "  --materials           print the materials as read (where each came from, what it\n"
    "                        became, every statement ignored) on stdout; render nothing\n"
    "  --stats FILE          write key=value statistics (timings, rays, photons, Table 1/2)\n"
    "  --variance FILE       also write the estimated variance of each pixel (an error bar;\n"
    "                        .pfm keeps it exact; docs/error-bars.md)\n"
    "  --pt-paths EXPR       (--algo pt) keep only contributions whose path matches EXPR,\n"
    "                        e.g. all, caustic, noncaustic, 'ES*DL' (docs/path-expressions.md)\n"
    "  --aov FILE=EXPR       also write an image of exactly the paths matching EXPR\n"
    "                        (repeatable, at most 16)\n"
    "  --photons-deposit N   photon pass stops at N stored photons (default 50000)\n"
    "  --photons-emit M      ... or at M emitted photons, whichever first (default 400000)\n"
    "  --photon-aim on|off   (hybrid) aim photons at the specular objects (default on)\n"
    "  --fresnel-split on|off|K  an eye path's first glass vertex (its first K, 0 to 4)\n"
    "                        takes both its reflection and its refraction, each weighted\n"
    "                        by Fresnel (default on = 1; off = 0)\n"
    "  --shading-normals on|off  smooth shading from the meshes' OBJ vn (default on);\n"
    "                        off: every triangle flat, as if the files had no vn\n";
/* Split in two: ISO C99 promises string literals of 4095 characters only. */
static const char usage_more[] =
    "  --alpha A             SPPM radius reduction, Eq. 1/2, in (0,1) (default 0.7)\n"
    "  --radius K            initial gather radius in pixel footprints (default 2)\n"
    "  --radius-schedule progressive|global  the radius per pixel by Eq. 1/2 (default),\n"
    "                        or by pass number alone [Knaus & Zwicker 2011], passes\n"
    "                        independent, as slices need (docs/farm.md)\n"
    "  --max-depth N         safety cap on path vertices (default 1024; Russian roulette\n"
    "                        ends paths long before, so this is not a bias knob in practice)\n"
    "  --rr-depth N          Russian roulette from this bounce on (default 3)\n"
    "  --preview SECONDS     rewrite the image files every SECONDS while rendering\n"
    "  --quiet               no progress bar or pass summary on stderr\n"
    "  --help, --version\n"
    "\n"
    "Numbers are decimal, as in scene files: 12, -0.5, .5, 2e-3, +8 (no hex, inf or\n"
    "nan); integer options take digits only.  A value out of an option's range is an\n"
    "error that states the range, never clamped or rounded.\n"
    "No bias knob (clamping, radius floor) exists; --stats says so (bias.clamp=none).\n"
    "Exit status: 0 ok, 1 write/memory failure, 2 bad input, 130 interrupted.\n";


static int bad_usage(const char *fmt, const char *arg)
{
    fprintf(stderr, "mcpm: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n%s%s", usage_text, usage_more);
    return 2;
}

/* What the options that take a word (not a number) want, for their
 * messages; numeric options state their ranges in num_opts below. */
#define OPT_IMG_WANTS "a file ending in .png, .ppm or .pfm, or FORMAT:FILE as pfm:- (stdout)"
#define OPT_AOV_WANTS "FILE=EXPR, FILE ending in .png, .ppm or .pfm, or FORMAT:FILE as pfm:-"

#define OPT_CAMERA_WANTS "EYE,LOOK,UP,FOV: 10 numbers, as 0,1,5,0,1,0,0,1,0,40"

static const char *opt_wants(const char *opt)
{
    static const char *const t[][2] = {{"-o", OPT_IMG_WANTS},
                                       {"--stats", "a file name, - for standard output"},
                                       {"--variance", OPT_IMG_WANTS},
                                       {"--algo", "hybrid, pt or sppm"},
                                       {"--pt-paths", "a path expression"},
                                       {"--photon-aim", "on or off"},
                                       {"--fresnel-split", "on, off or 0 to 4"},
                                       {"--aov", OPT_AOV_WANTS},
                                       {"--checkpoint", "a file name"},
                                       {"--resume", "a checkpoint file"},
                                       {"--radius-schedule", "progressive or global"},
                                       {"--iterations-range", "A:B, integers 0 <= A < B <= 1000000000"},
                                       {"--shading-normals", "on or off"},
                                       {"--balance", "fixed or auto"},
                                       {"--target-region", "X0,Y0,X1,Y1, integers"},
                                       {"--camera", OPT_CAMERA_WANTS}};
    size_t i;
    for (i = 0; i < sizeof t / sizeof t[0]; i++)
        if (strcmp(opt, t[i][0]) == 0)
            return t[i][1];
    return NULL;
}

/* Every option-value message has this one shape:
 *   mcpm: OPTION 'VALUE': PROBLEM (WHAT IS ALLOWED)        */
static int bad_value(const char *opt, const char *val, const char *problem, const char *allowed)
{
    if (val)
        fprintf(stderr, "mcpm: %s '%s': %s (%s)\n%s%s", opt, val, problem, allowed, usage_text,
                usage_more);
    else
        fprintf(stderr, "mcpm: %s: %s (%s)\n%s%s", opt, problem, allowed, usage_text, usage_more);
    return 2;
}

/* FILE=EXPR is split in place (argv strings are the program's to modify
 * [C99 5.1.2.2.1]), so no fixed-size buffer can shorten a long FILE into
 * another file's name. */
static int parse_aov(struct cli *c, char *arg)
{
    char *eq = strchr(arg, '=');
    int i = c->ro.naov;
    if (!eq || eq == arg || !eq[1])
        return bad_value("--aov", arg, "not FILE=EXPR", OPT_AOV_WANTS);
    if (i >= PT_MAX_AOV)
        return bad_value("--aov", arg, "one too many", "at most 16 --aov");
    *eq = '\0';
    if (!img_ext_known(arg)) {
        *eq = '=';
        return bad_value("--aov", arg, "unknown image extension", OPT_AOV_WANTS);
    }
    c->aov_path[i] = arg;
    c->ro.aov_expr[i] = eq + 1;
    c->ro.naov++;
    return 0;
}

/* Options that take a number: name, grammar, range and where it goes
 * (dispatched in the switch below).  This table is the one statement of
 * each range: messages print it from here, and where the library has a cap
 * (SCHED_MAX_THREADS) the table uses it, so no second range can disagree.
 * Numbers follow the scene files' grammar (lex_number, lex_integer);
 * integers are read exactly, so a 64-bit --seed is never rounded. */
enum num_dest {
    N_ITERATIONS, N_SPP, N_THREADS, N_SEED, N_TIME, N_DEPOSIT, N_EMIT, N_ALPHA, N_RADIUS,
    N_MAX_DEPTH, N_RR_DEPTH, N_PREVIEW, N_CKPT_EVERY, N_TARGET
};

struct num_opt {
    const char *name;
    int integer;      /* integer grammar and bounds [ilo, ihi], else a real */
    uint64_t ilo, ihi;
    double lo, hi;    /* real bounds, exclusive where open_lo / open_hi */
    int open_lo, open_hi;
    enum num_dest dest;
};

static const struct num_opt num_opts[] = {
    {"--iterations", 1, 1, 1000000000, 0, 0, 0, 0, N_ITERATIONS},
    {"--spp", 1, 1, 65536, 0, 0, 0, 0, N_SPP},
    {"--threads", 1, 1, SCHED_MAX_THREADS, 0, 0, 0, 0, N_THREADS},
    {"--seed", 1, 0, UINT64_MAX, 0, 0, 0, 0, N_SEED},
    {"--time", 0, 0, 0, 0, 1e9, 0, 0, N_TIME},
    {"--photons-deposit", 1, 1, 2000000000, 0, 0, 0, 0, N_DEPOSIT},
    {"--photons-emit", 1, 1, 2000000000, 0, 0, 0, 0, N_EMIT},
    {"--alpha", 0, 0, 0, 0, 1, 1, 1, N_ALPHA},
    {"--radius", 0, 0, 0, 1e-6, 1e6, 0, 0, N_RADIUS},
    {"--max-depth", 1, 1, 1000000, 0, 0, 0, 0, N_MAX_DEPTH},
    {"--rr-depth", 1, 0, 1000000, 0, 0, 0, 0, N_RR_DEPTH},
    {"--preview", 0, 0, 0, 0.01, 1e9, 0, 0, N_PREVIEW},
    {"--checkpoint-every", 0, 0, 0, 0, 1e9, 0, 0, N_CKPT_EVERY},
    {"--target-error", 0, 0, 0, 0, 1e9, 1, 0, N_TARGET},
};

/* A real bound as a reader writes it: 1000000000, 0.01, 1e-6. */
static void num_text(double v, char *buf, size_t n)
{
    char *x;
    snprintf(buf, n, "%.15g", v);
    if ((x = strstr(buf, "e-0")) != NULL || (x = strstr(buf, "e+0")) != NULL)
        memmove(x + 2, x + 3, strlen(x + 3) + 1);
}

/* "an integer in [1, 256]", "a number in (0, 1)" */
static void num_range(const struct num_opt *o, char *buf, size_t n)
{
    char lo[32], hi[32];
    if (o->integer) {
        snprintf(buf, n, "an integer in [%llu, %llu]", (unsigned long long)o->ilo,
                 (unsigned long long)o->ihi);
        return;
    }
    num_text(o->lo, lo, sizeof lo);
    num_text(o->hi, hi, sizeof hi);
    snprintf(buf, n, "a number in %c%s, %s%c", o->open_lo ? '(' : '[', lo, hi,
             o->open_hi ? ')' : ']');
}

/* Read `val` for option o: 0, LEX_ESYNTAX or LEX_ERANGE. */
static int num_read(const struct num_opt *o, const char *val, uint64_t *iv, double *dv)
{
    int neg = 0, r;
    if (o->integer) {
        if ((r = lex_integer(val, &neg, iv)) != 0)
            return r;
        return (neg && *iv) || *iv < o->ilo || *iv > o->ihi ? LEX_ERANGE : 0;
    }
    if ((r = lex_number(val, dv)) != 0)
        return r;
    if (o->open_lo ? !(*dv > o->lo) : !(*dv >= o->lo))
        return LEX_ERANGE;
    return (o->open_hi ? !(*dv < o->hi) : !(*dv <= o->hi)) ? LEX_ERANGE : 0;
}

static int parse_number_opt(struct cli *c, const char *opt, const char *val)
{
    const struct num_opt *o = NULL;
    char allowed[96];
    uint64_t iv = 0;
    double v = 0;
    size_t i;
    int r;
    for (i = 0; i < sizeof num_opts / sizeof num_opts[0]; i++)
        if (strcmp(opt, num_opts[i].name) == 0)
            o = &num_opts[i];
    if (!o)
        return 1; /* not a numeric option */
    num_range(o, allowed, sizeof allowed);
    if (!val)
        return bad_value(opt, NULL, "missing value", allowed);
    if ((r = num_read(o, val, &iv, &v)) != 0)
        return bad_value(opt, val,
                         r == LEX_ERANGE ? "out of range"
                         : o->integer    ? "not a decimal integer"
                                         : "not a decimal number",
                         allowed);
    switch (o->dest) {
    case N_ITERATIONS: c->iterations = (int)iv; break;
    case N_SPP: c->ro.spp = (int)iv; break;
    case N_THREADS: c->ro.threads = (int)iv; break;
    case N_SEED: c->ro.seed = iv; break;
    case N_TIME: c->time_limit = v; break;
    case N_DEPOSIT: c->ro.photons_deposit = (long)iv; break;
    case N_EMIT: c->ro.photons_emit = (long)iv; break;
    case N_ALPHA: c->ro.alpha = v; break;
    case N_RADIUS: c->ro.radius_scale = v; break;
    case N_MAX_DEPTH: c->ro.max_depth = (int)iv; break;
    case N_RR_DEPTH: c->ro.rr_depth = (int)iv; break;
    case N_PREVIEW: c->preview = v; break;
    case N_CKPT_EVERY: c->checkpoint_every = v; break;
    case N_TARGET: c->ro.target_error = v; break;
    }
    return 0;
}

/* --size WxH: two integers of the number grammar, each in [1, SCENE_MAX_RES]. */
static int parse_size(struct cli *c, const char *v)
{
    char w[32], allowed[64];
    const char *x = v ? strchr(v, 'x') : NULL;
    uint64_t mw = 0, mh = 0;
    int nw = 0, nh = 0, rw, rh;
    size_t n = x ? (size_t)(x - v) : 0;
    snprintf(allowed, sizeof allowed, "WxH, integers in [1, %d]", SCENE_MAX_RES);
    if (!v)
        return bad_value("--size", NULL, "missing value", allowed);
    if (!x || n >= sizeof w)
        return bad_value("--size", v, "not WxH", allowed);
    memcpy(w, v, n);
    w[n] = '\0';
    rw = lex_integer(w, &nw, &mw);
    rh = lex_integer(x + 1, &nh, &mh);
    if (rw == LEX_ESYNTAX || rh == LEX_ESYNTAX)
        return bad_value("--size", v, "not WxH", allowed);
    if (rw || rh || nw || nh || mw < 1 || mh < 1 || mw > SCENE_MAX_RES || mh > SCENE_MAX_RES)
        return bad_value("--size", v, "out of range", allowed);
    c->size_w = (int)mw;
    c->size_h = (int)mh;
    return 0;
}

/* --iterations-range A:B: decimal integers, 0 <= A < B <= 10^9. */
static int parse_range(struct cli *c, const char *v)
{
    const char *x = strchr(v, ':');
    char a[32];
    uint64_t ia = 0, ib = 0;
    int na = 0, nb = 0;
    size_t n = x ? (size_t)(x - v) : 0;
    if (!x || n >= sizeof a)
        return bad_value("--iterations-range", v, "not A:B", opt_wants("--iterations-range"));
    memcpy(a, v, n);
    a[n] = '\0';
    if (lex_integer(a, &na, &ia) || lex_integer(x + 1, &nb, &ib) || na || nb || ia >= ib ||
        ib > 1000000000)
        return bad_value("--iterations-range", v, "not a range A:B of iterations",
                         opt_wants("--iterations-range"));
    c->ro.first_iteration = (int)ia;
    c->iterations = (int)(ib - ia);
    c->range = 1;
    return 0;
}

/* --camera ex,ey,ez,lx,ly,lz,ux,uy,uz,fov: the numbers of a camera line,
 * checked as the scene reader checks one. */
static int parse_camera(struct cli *c, const char *v)
{
    double x[10];
    struct err e;
    const char *p = v;
    char num[64];
    int n = 0;
    size_t k;
    while (n < 10) {
        k = strcspn(p, ",");
        if (k >= sizeof num)
            return bad_value("--camera", v, "not a decimal number", OPT_CAMERA_WANTS);
        memcpy(num, p, k);
        num[k] = '\0';
        if (lex_number(num, &x[n++]) != 0)
            return bad_value("--camera", v, "not 10 decimal numbers", OPT_CAMERA_WANTS);
        if (!p[k])
            break;
        p += k + 1;
    }
    if (n != 10 || p[k])
        return bad_value("--camera", v, "not 10 numbers", OPT_CAMERA_WANTS);
    c->camera.eye = v3((real)x[0], (real)x[1], (real)x[2]);
    c->camera.look = v3((real)x[3], (real)x[4], (real)x[5]);
    c->camera.up = v3((real)x[6], (real)x[7], (real)x[8]);
    c->camera.fov_deg = (real)x[9];
    err_clear(&e);
    if (scene_camera_check(&c->camera, &e))
        return bad_value("--camera", v, e.msg, OPT_CAMERA_WANTS);
    c->have_camera = 1;
    return 0;
}

/* --target-region X0,Y0,X1,Y1: four integers of the number grammar; the
 * image's size checks them (target_init). */
static int parse_region(struct cli *c, const char *v)
{
    char buf[128], *p = buf, *q;
    uint64_t m;
    int i, neg;
    if (strlen(v) >= sizeof buf)
        return bad_value("--target-region", v, "too long", opt_wants("--target-region"));
    strcpy(buf, v);
    for (i = 0; i < 4; i++, p = q + 1) {
        q = p + strcspn(p, ",");
        if ((*q == ',') != (i < 3))
            return bad_value("--target-region", v, "not X0,Y0,X1,Y1", opt_wants("--target-region"));
        *q = '\0';
        if (lex_integer(p, &neg, &m) || (neg && m) || m > SCENE_MAX_RES)
            return bad_value("--target-region", v, "not four integers in [0, image size]",
                             opt_wants("--target-region"));
        c->ro.target_region[i] = (int)m;
    }
    if (c->ro.target_region[2] == 0 && c->ro.target_region[3] == 0)
        return bad_value("--target-region", v, "empty", opt_wants("--target-region"));
    c->region = 1;
    return 0;
}

/* Compile a path expression of option `opt` now, so its error names the
 * option and comes before any scene is read. */
static int check_expr(const char *opt, const char *src)
{
    struct pathexpr p;
    struct err e;
    err_clear(&e);
    if (pathexpr_compile(src, &p, &e) == 0) {
        pathexpr_free(&p);
        return 0;
    }
    fprintf(stderr, "mcpm: %s: %s\n", opt, e.msg);
    return 2;
}

/* The options of a render split in time or across machines
 * (docs/farm.md); 1: `a` is none of them, else 0 or an exit status. */
static int parse_farm_opt(struct cli *c, const char *a, char *v)
{
    if (strcmp(a, "--checkpoint") == 0) {
        c->checkpoint = v;
    } else if (strcmp(a, "--resume") == 0) {
        c->resume = v;
    } else if (strcmp(a, "--radius-schedule") == 0) {
        if (strcmp(v, "progressive") && strcmp(v, "global"))
            return bad_value(a, v, "unknown schedule", opt_wants(a));
        c->ro.radius_global = strcmp(v, "global") == 0;
    } else if (strcmp(a, "--iterations-range") == 0) {
        return parse_range(c, v);
    } else {
        return 1;
    }
    return 0;
}

/* An option that takes a word (-o, --stats, --algo, --pt-paths, --aov,
 * --size); v is its value, NULL when argv ended.  0 or an exit status. */
/* --fresnel-split on|off|K: the glass vertices an eye path splits at
 * (on = 1, off = 0, K one digit up to PT_SPLIT_MAX). */
static int parse_split(struct cli *c, const char *v)
{
    if (strcmp(v, "on") == 0 || strcmp(v, "off") == 0)
        c->ro.fresnel_split = strcmp(v, "on") == 0;
    else if (v[0] >= '0' && v[0] <= '0' + PT_SPLIT_MAX && v[1] == '\0')
        c->ro.fresnel_split = v[0] - '0';
    else
        return bad_value("--fresnel-split", v, "neither on, off nor a count of 0 to 4",
                         opt_wants("--fresnel-split"));
    return 0;
}

static int parse_word_opt(struct cli *c, const char *a, char *v)
{
    if (!v && strcmp(a, "--size") == 0)
        return parse_size(c, NULL);
    if (!v)
        return opt_wants(a) ? bad_value(a, NULL, "missing value", opt_wants(a))
                            : bad_usage("unknown option '%s'", a);
    if (strcmp(a, "-o") == 0) {
        if (!img_ext_known(v))
            return bad_value("-o", v, "unknown image extension", opt_wants("-o"));
        c->out = v;
    } else if (strcmp(a, "--stats") == 0) {
        c->stats = v;
    } else if (strcmp(a, "--variance") == 0) {
        if (!img_ext_known(v))
            return bad_value(a, v, "unknown image extension", opt_wants(a));
        c->variance = v;
        c->ro.variance = 1;
    } else if (strcmp(a, "--algo") == 0) {
        if (strcmp(v, "hybrid") == 0)
            c->ro.algo = RENDER_HYBRID;
        else if (strcmp(v, "pt") == 0)
            c->ro.algo = RENDER_PT;
        else if (strcmp(v, "sppm") == 0)
            c->ro.algo = RENDER_SPPM;
        else
            return bad_value("--algo", v, "unknown algorithm", opt_wants("--algo"));
    } else if (strcmp(a, "--pt-paths") == 0) {
        c->ro.pt_paths = v;
    } else if (strcmp(a, "--photon-aim") == 0) {
        if (strcmp(v, "on") && strcmp(v, "off"))
            return bad_value(a, v, "neither on nor off", opt_wants(a));
        c->ro.photon_aim = strcmp(v, "on") == 0;
    } else if (strcmp(a, "--fresnel-split") == 0) {
        return parse_split(c, v);
    } else if (strcmp(a, "--balance") == 0) {
        if (strcmp(v, "fixed") && strcmp(v, "auto"))
            return bad_value(a, v, "neither fixed nor auto", opt_wants(a));
        c->ro.balance = strcmp(v, "auto") == 0;
    } else if (strcmp(a, "--target-region") == 0) {
        return parse_region(c, v);
    } else if (strcmp(a, "--shading-normals") == 0) {
        if (strcmp(v, "on") && strcmp(v, "off"))
            return bad_value(a, v, "neither on nor off", opt_wants(a));
        c->flat = strcmp(v, "off") == 0;
    } else if (strcmp(a, "--aov") == 0) {
        return parse_aov(c, v);
    } else if (strcmp(a, "--size") == 0) {
        return parse_size(c, v);
    } else if (strcmp(a, "--camera") == 0) {
        return parse_camera(c, v);
    } else {
        int rc = parse_farm_opt(c, a, v);
        return rc == 1 ? bad_usage("unknown option '%s'", a) : rc;
    }
    return 0;
}

/* The options that only make sense together; -1 to continue. */
static int cli_check(struct cli *c)
{
    if (c->range && !c->checkpoint)
        return bad_usage("%s", "--iterations-range writes a slice: name it with --checkpoint FILE");
    if (c->range && c->ro.algo != RENDER_PT && !c->ro.radius_global)
        return bad_usage("%s", "--iterations-range needs --radius-schedule global (the "
                               "progressive radius of an iteration depends on the ones before)");
    if (c->range && c->time_limit > 0)
        return bad_usage("%s", "--iterations-range renders its iterations: no --time");
    if (c->range && c->ro.balance)
        return bad_usage("%s", "--iterations-range cannot take --balance auto (its budget follows "
                               "the iterations before the slice's; use the fixed balance)");
    if (c->range && c->ro.target_error > 0)
        return bad_usage("%s", "--iterations-range renders its iterations: no --target-error "
                               "(a slice cannot see the merged image's error)");
    if (c->region && !(c->ro.target_error > 0))
        return bad_usage("%s", "--target-region needs --target-error");
    if (!c->out && !c->range)
        c->out = "mcpm.png";
    if (!c->iterations && c->time_limit <= 0 && !(c->ro.target_error > 0))
        c->iterations = 32;
    return -1;
}

/* Returns -1 to continue, or an exit status. */
int cli_parse(struct cli *c, int argc, char **argv)
{
    int i;
    memset(c, 0, sizeof *c);
    render_opts_default(&c->ro);
    c->ro.threads = sched_cpu_count();
    c->out = NULL;
    c->checkpoint_every = 600;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int rc;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            printf("%s%s", usage_text, usage_more);
            return 0;
        } else if (strcmp(a, "--version") == 0) {
            printf("mcpm %s (real=%s, threads=%s)\n", MCPM_VERSION, REAL_NAME,
                   MCPM_HAVE_THREADS ? "pthreads" : "none");
            return 0;
        } else if (strcmp(a, "--quiet") == 0) {
            c->quiet = 1;
            continue;
        } else if (strcmp(a, "--materials") == 0) {
            c->materials = 1;
            continue;
        } else if (a[0] != '-' || strcmp(a, "-") == 0) {
            if (c->scene)
                return bad_usage("more than one scene given: '%s'", a);
            c->scene = a;
            continue;
        }
        rc = parse_number_opt(c, a, v);
        if (rc == 0) {
            i++;
            continue;
        }
        if (rc != 1)
            return rc;
        if ((rc = parse_word_opt(c, a, i + 1 < argc ? argv[i + 1] : NULL)) != 0)
            return rc;
        i++;
    }
    if (c->ro.pt_paths && check_expr("--pt-paths", c->ro.pt_paths))
        return 2;
    for (i = 0; i < c->ro.naov; i++)
        if (check_expr("--aov", c->ro.aov_expr[i]))
            return 2;
    if (!c->scene)
        return bad_usage("%s", "no scene file given");
    return cli_check(c);
}

