/* test_materials.c -- the material table mcpm built, as `--materials`
 * prints it and `--stats` counts it.
 *
 * Oracles: the mapping table of docs/scene-format.md ("OBJ/MTL import")
 * applied by hand to the corpus tests/mtl/: tests/mtl/cases.materials and
 * tests/mtl/override.materials are the tables written out by hand -- each
 * material's file:line, the scene line that makes what it became, each
 * statement whose value it does not use (Ka always; Ns and the other
 * unmodelled statements; Kd on a mirror, Ks on glass or on a diffuse
 * surface, Tr beside d, a transparency on an opaque kind; a zero colour or
 * an opaque d asks for nothing), the mapping's changes, and which
 * definitions a scene `material` replaced; the --stats counts are those
 * tables counted.  Runs $MCPM_BIN (default build/mcpm) for the CLI.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "materials.h"
#include "parse.h"
#include "stats.h"
#include "test.h"

static long slurp(const char *path, char *buf, long cap)
{
    FILE *f = fopen(path, "rb");
    long n;
    if (!f)
        return -1;
    n = (long)fread(buf, 1, (size_t)cap - 1, f);
    fclose(f);
    buf[n] = '\0';
    return n;
}

/* The table of `scene` against the file `want`; its counts in *c. */
static void table(const char *scene, const char *want, struct materials_counts *c)
{
    static char got[16384], exp[16384];
    struct scene s;
    struct err e;
    FILE *f = tmpfile();
    long n;
    int r = parse_scene_file(scene, &s, &e);
    TEST_ASSERT(r == 0 && f, "%s loads: %s:%d: %s", scene, e.file, e.line, e.msg);
    if (r || !f) {
        scene_free(&s);
        return;
    }
    TEST_ASSERT(materials_write(&s, scene, f) == 0, "%s: written", scene);
    rewind(f);
    n = (long)fread(got, 1, sizeof got - 1, f);
    got[n] = '\0';
    fclose(f);
    TEST_ASSERT(slurp(want, exp, sizeof exp) > 0, "read %s", want);
    TEST_ASSERT(strcmp(got, exp) == 0, "%s: the table\n%s\n  want (%s)\n%s", scene, got, want, exp);
    materials_count(&s, c);
    scene_free(&s);
}

static void want_counts(const char *what, const struct materials_counts *c, int n, int mtl,
                        int scene, int dflt, int replaced, int changed, int ignored, int unused,
                        int emissive)
{
    TEST_ASSERT(c->n == n && c->from_mtl == mtl && c->from_scene == scene && c->dflt == dflt &&
                    c->replaced == replaced && c->changed == changed && c->ignored == ignored &&
                    c->unused == unused && c->emissive == emissive,
                "%s: n %d mtl %d scene %d default %d replaced %d changed %d ignored %d unused %d "
                "emissive %d",
                what, c->n, c->from_mtl, c->from_scene, c->dflt, c->replaced, c->changed,
                c->ignored, c->unused, c->emissive);
}

/* The --stats section: the counts under their keys. */
static void test_stats(const struct materials_counts *c)
{
    static char buf[16384];
    struct analyse_result an;
    struct stats_counters st;
    struct stats_input in;
    FILE *f = tmpfile();
    long n;
    memset(&an, 0, sizeof an);
    memset(&st, 0, sizeof st);
    memset(&in, 0, sizeof in);
    in.algo = "pt";
    in.an = &an;
    in.st = &st;
    in.materials = *c;
    TEST_ASSERT(f && stats_write(&in, f) == 0, "stats written");
    if (!f)
        return;
    rewind(f);
    n = (long)fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    TEST_ASSERT(strstr(buf, "\nmaterials=7\nmaterials.from_mtl=7\nmaterials.from_scene=0\n"
                            "materials.default=0\nmaterials.replaced=0\nmaterials.changed=3\n"
                            "materials.ignored_statements=12\nmaterials.unused=3\n"
                            "materials.emissive=0\n") != NULL,
                "the materials section of --stats:\n%s", buf);
}

static void test_cli(void)
{
    static char out[16384], exp[16384];
    const char *bin = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    const char *tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    char cmd[4096], path[1024], png[1024];
    int rc;
    snprintf(path, sizeof path, "%s/materials.out", tmp);
    snprintf(png, sizeof png, "%s/materials.png", tmp);
    remove(png);
    snprintf(cmd, sizeof cmd, "%s --materials -o %s tests/mtl/cases.scene >%s 2>/dev/null", bin,
             png, path);
    rc = system(cmd);
    TEST_ASSERT(WIFEXITED(rc) && WEXITSTATUS(rc) == 0, "mcpm --materials: exit 0");
    slurp(path, out, sizeof out);
    slurp("tests/mtl/cases.materials", exp, sizeof exp);
    TEST_ASSERT(strcmp(out, exp) == 0, "mcpm --materials prints the table:\n%s", out);
    TEST_ASSERT(slurp(png, exp, sizeof exp) < 0, "--materials renders nothing");
    /* a scene nothing lights still shows its table (to find the lamp) */
    snprintf(cmd, sizeof cmd, "%s --materials tests/objscene/dark.obj >%s 2>/dev/null", bin, path);
    rc = system(cmd);
    slurp(path, out, sizeof out);
    TEST_ASSERT(WIFEXITED(rc) && WEXITSTATUS(rc) == 0 &&
                    strstr(out, "tests/objscene/dark.obj:5: material default diffuse 0.8 0.8 0.8  "
                                "# 1 triangle\n"),
                "a dark OBJ's table, its default material at its first face:\n%s", out);
}

int main(void)
{
    struct materials_counts c;
    memset(&c, 0, sizeof c);
    table("tests/mtl/cases.scene", "tests/mtl/cases.materials", &c);
    want_counts("cases", &c, 7, 7, 0, 0, 0, 3, 12, 3, 0);
    test_stats(&c);
    memset(&c, 0, sizeof c);
    table("tests/mtl/override.scene", "tests/mtl/override.materials", &c);
    want_counts("override", &c, 7, 5, 2, 0, 2, 2, 8, 3, 1);
    test_cli();
    return TEST_REPORT("materials");
}
