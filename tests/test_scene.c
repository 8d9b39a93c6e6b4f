/* test_scene.c -- the scene's load-time checks: faces that repeat an
 * earlier face.
 *
 * Oracles: hand-counted repeats (scene_count_repeated_faces: the same three
 * vertex positions in the same cyclic order, whatever the indices; the
 * reversed face is another face); a scene read through parse_scene_string
 * carries one warning, at the first repeating face's line, counting the
 * repeats and the reversed copy (which covers the same area: overlap.h);
 * a scene without repeats carries none.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "scene.h"
#include "test.h"

#define CAM "camera 0 0 5  0 0 0  0 1 0  40\nmaterial w diffuse 0.5 0.5 0.5\nuse w\n"

/* The warning of `kind` in s, or NULL (its count in *count). */
static const struct err *warning(const struct scene *s, const char *kind, int *count)
{
    return err_warning_find(&s->warnings, kind, count);
}

/* Through the reader: `f 1 2 3` three times, once rotated (`f 2 3 1`),
 * once over other vertices at the same places (4 5 6), once reversed, and
 * a distinct face beside it: 5 faces cover an earlier one, the first at
 * line 12 (over line 11). */
static void test_reader(void)
{
    static const char text[] = CAM "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                   "f 1 2 3\nf 1 2 3\nf 1 2 3\nf 2 3 1\nf 4 5 6\nf 1 3 2\nf 2 7 3\n";
    static const char want[] = "5 faces repeat or overlap an earlier face in the same plane (this "
                               "one overlaps the face at dup.scene:11); all are kept, as the file "
                               "says: a ray meets both at one distance and which it sees is "
                               "rounding's choice (other renderers shade such faces differently)";
    struct scene s;
    struct err e;
    const struct err *w;
    int n;
    TEST_ASSERT(parse_scene_string(text, "dup.scene", &s, &e) == 0, "repeats load: %s", e.msg);
    TEST_ASSERT(s.ntris == 7, "every face kept: %d of 7", s.ntris);
    w = warning(&s, "repeated face", &n);
    TEST_ASSERT(w != NULL && n == 1, "one repeated-face warning (%d)", n);
    if (w) {
        TEST_ASSERT(strcmp(w->file, "dup.scene") == 0 && w->line == 12, "at %s:%d", w->file, w->line);
        TEST_ASSERT(strcmp(w->msg, want) == 0, "message \"%s\"", w->msg);
    }
    scene_free(&s);
    TEST_ASSERT(parse_scene_string(CAM "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 2 3 1\n", "one.scene", &s,
                                   &e) == 0,
                "one repeat loads: %s", e.msg);
    w = warning(&s, "repeated face", &n);
    TEST_ASSERT(w && strncmp(w->msg, "1 face repeats or overlaps an earlier face", 42) == 0, "singular: \"%s\"",
                w ? w->msg : "-");
    scene_free(&s);
    TEST_ASSERT(parse_scene_string(CAM "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n", "quad.scene", &s,
                                   &e) == 0,
                "a quad loads: %s", e.msg);
    TEST_ASSERT(!warning(&s, "repeated face", &n) && s.warnings.n == 0, "a quad repeats nothing");
    scene_free(&s);
}

static void add_tri3(struct scene *s, vec3 a, vec3 b, vec3 c)
{
    int i = scene_add_vert(s, a, NULL);
    scene_add_vert(s, b, NULL);
    scene_add_vert(s, c, NULL);
    scene_add_tri(s, i, i + 1, i + 2, 0, NULL);
}

/* The count itself: n copies of a face give n - 1; -0 and +0 are the
 * same position; faces an ulp apart, or reversed, are not repeats. */
static void test_count(void)
{
    struct scene s;
    struct err e;
    int i;
    vec3 a = v3(0, 0, 0), b = v3(1, 0, 0), c = v3(0, 1, 0);
    scene_init(&s);
    TEST_ASSERT(scene_count_repeated_faces(&s, &e) == 0, "empty scene");
    for (i = 0; i < 1000; i++)
        add_tri3(&s, i % 3 == 0 ? a : i % 3 == 1 ? b : c, i % 3 == 0 ? b : i % 3 == 1 ? c : a,
                 i % 3 == 0 ? c : i % 3 == 1 ? a : b);
    TEST_ASSERT(scene_count_repeated_faces(&s, &e) == 999, "1000 rotated copies: %d repeats, want 999",
                scene_count_repeated_faces(&s, &e));
    add_tri3(&s, v3(-R(0.0), 0, 0), b, c);
    add_tri3(&s, a, c, b);
    add_tri3(&s, v3(R(1.0) + REAL_EPSILON, 0, 0), c, a);
    TEST_ASSERT(scene_count_repeated_faces(&s, &e) == 1000, "-0 repeats, reversed and nudged do not: %d",
                scene_count_repeated_faces(&s, &e));
    scene_free(&s);
}

int main(void)
{
    test_reader();
    test_count();
    return TEST_REPORT("scene");
}
