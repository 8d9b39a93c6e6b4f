/* cli.h -- mcpm's command line: the options, their ranges and messages,
 * parsed from argv into one struct cli (the render's options, the scene
 * and the outputs).  The usage text (--help) lives beside the parser, so
 * the two cannot drift apart.  Printing is allowed here: cli is, with
 * main.c, the program's top layer.
 *
 * Owns nothing: the strings point into argv.  Not thread-safe (nothing
 * needs it to be).
 */
#ifndef MCPM_CLI_H
#define MCPM_CLI_H

#include "render.h"

struct cli {
    struct render_opts ro;
    const char *scene, *out, *stats, *variance;
    const char *checkpoint, *resume; /* --checkpoint, --resume (NULL: none) */
    double checkpoint_every;         /* seconds between checkpoints (default 600) */
    int range;                       /* --iterations-range A:B given (A in ro) */
    const char *aov_path[PT_MAX_AOV]; /* into argv: see parse_aov */
    int iterations, quiet, size_w, size_h;
    int region;                       /* --target-region was given */
    int flat; /* --shading-normals off: scene_drop_normals after loading */
    double time_limit, preview;
    struct scene_camera camera; /* --camera, when have_camera */
    int have_camera;
    int materials;              /* --materials: print the material table, render nothing */
};

/* Parse argv into c (render options from render_opts_default, threads
 * from the cores).  Returns -1 to go on and render, or the exit status to
 * stop with: 0 after --help or --version (printed on stdout), 2 after a
 * usage error (printed on stderr as "mcpm: ..."). */
int cli_parse(struct cli *c, int argc, char **argv);

#endif
