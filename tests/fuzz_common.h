/* fuzz_common.h -- what the two fuzz targets share: cutting one input into
 * files, the private folder they live in, the readers' entry points, the
 * invariants of a parsed scene, and the plain main() that replays files
 * (docs/verification.md, "Hostile input").
 *
 *   tests/fuzz_reader.c   parse, check the scene's invariants, build the
 *                         BVH and the light table: the readers alone, at
 *                         thousands of inputs a second
 *   tests/fuzz_scene.c    the same, then a 4x4 render with each algorithm:
 *                         what the renderer makes of what the readers let in
 *
 * One input may hold several files:
 *
 *     #@main.scene          a marker line "#@NAME" starts a file NAME
 *     camera ...            (NAME: 1-32 of [A-Za-z0-9_.-], not starting
 *     include a.obj          with '.'; at most FUZZ_MAX_FILES files)
 *     #@a.obj
 *     mtllib a.mtl ...
 *
 * Without a leading marker the whole input is one file, "main.scene".  The
 * first file is the entry and its extension picks the reader: `.obj` goes
 * to obj_load_text() (then a default camera is added), `.mtl` is loaded
 * through a two-triangle OBJ whose `mtllib` names it (the MTL reader has no
 * in-memory entry and needs none), anything else to parse_scene_string().
 * An entry holding a NUL byte goes to the file readers instead (the
 * in-memory ones take C strings and would stop at the NUL; the CLI reads
 * files), so both paths are fuzzed and NUL means what it means on disk.
 *
 * The file system.  The entry is parsed from memory, but `include` and
 * `mtllib` open files.  Every file of the input is written into a private
 * empty folder made once per process (mkdtemp under $TMPDIR or /tmp) and
 * the entry is named as if it lived there, so relative paths resolve to the
 * input's own files and to nothing else; the files are removed after each
 * run.  (A one-file input whose entry cannot open a file -- no `include`,
 * no `mtllib`, no NUL, not .mtl -- is not written at all.)  An input that could name a path outside that folder -- any "..",
 * or a '/' that starts a token, outside comments -- is skipped unparsed:
 * the harness must never read a device, a FIFO or the user's files,
 * whatever the fuzzer writes.  That folder is the one piece of process-wide
 * state (the entry point's signature leaves no other place for it).
 *
 * Unless MCPM_LIBFUZZER is defined, each target's main() calls fuzz_main(),
 * which runs every file named on the command line through the target and
 * prints one line per input, so a plain build replays crashes, AFL++ drives
 * it with `@@`, and `make test` (tests/cli/test_bad.c) runs it over scenes/ and
 * tests/bad/:
 *
 *     TARGET FILE...       each FILE is one input; a FILE without a
 *                          marker is named by its basename when that
 *                          is a valid NAME, else "main.scene"
 *     TARGET -b FILE...    all FILEs together form one input, each
 *                          under its basename (a scene with its .obj)
 */
#ifndef MCPM_FUZZ_COMMON_H
#define MCPM_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"
#include "scene.h"

#define FUZZ_MAX_FILES 8
#define FUZZ_NAME_MAX 32

/* What happened to one input (main() prints it; the fuzzer ignores it). */
enum fuzz_result { FUZZ_ACCEPTED, FUZZ_REFUSED, FUZZ_LATE_ERROR, FUZZ_SKIPPED };

struct fuzz_file {
    char name[FUZZ_NAME_MAX + 1];
    const char *text;
    size_t len;
};

/* One input, cut into its files and written into the private folder. */
struct fuzz_input {
    struct fuzz_file f[FUZZ_MAX_FILES];
    int nf;
    int written; /* are the files on disk? */
};

/* A finding: say what, then abort so that the fuzzer keeps the input. */
void fuzz_fail(const char *what, const char *detail);

/* Cut data into files and write them; 0, or 1 if the input could name a
 * path outside the private folder (nothing written: skip it). */
int fuzz_input_open(struct fuzz_input *in, const uint8_t *data, size_t size, const char *dflt);

/* Remove the files fuzz_input_open wrote. */
void fuzz_input_close(const struct fuzz_input *in);

/* Parse the entry file (in->f[0]) into s, then check every promise of
 * scene.h about a parsed scene (a broken one is a finding: fuzz_fail).
 * 0, or -1 with e filled (refused; s is still freed by scene_free). */
int fuzz_parse_checked(const struct fuzz_input *in, struct scene *s, struct err *e);

/* Build the BVH and the light table over s, as every render does, and free
 * them; 0, or -1 with e filled. */
int fuzz_build(const struct scene *s, struct err *e);

/* One run of a target over one input: what happened; e for FUZZ_REFUSED
 * and FUZZ_LATE_ERROR, note (may be left "") for FUZZ_ACCEPTED. */
typedef enum fuzz_result (*fuzz_run_fn)(const uint8_t *data, size_t size, const char *dflt,
                                        char *note, size_t cap, struct err *e);

/* The plain main(): `name` for usage, `accepted` what to print for
 * FUZZ_ACCEPTED ("rendered", "built"). */
int fuzz_main(int argc, char **argv, const char *name, const char *accepted, fuzz_run_fn run);

#endif
