/* test_scenefiles.c -- the user's own files as the scene: `mcpm model.obj`
 * (a bare OBJ with mtllib/usemtl), the default camera that frames its
 * bounding box, `--camera EYE,LOOK,UP,FOV` over any scene's camera, and a
 * scene with nothing that emits: exit 2 with a message that says how to
 * add a light.
 *
 * Oracles: the default camera's closed form (docs/scene-format.md,
 * "Scenes without a camera": eye on +z of the box's centre at r / sin(fov/2),
 * r half the box's diagonal, 40 degrees, y up); a render with --camera
 * equal to a scene's own camera line is the same image, byte for byte; the
 * messages and exit statuses as documented.  Runs $MCPM_BIN (default
 * build/mcpm) with scratch files in $MCPM_TMP.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "parse.h"
#include "test.h"

static const char *bin, *tmp;

/* Run `mcpm ARGS` with stderr to a file; its exit status, stderr in err. */
static int run(const char *args, char *err, size_t n)
{
    char cmd[4096], path[512];
    FILE *f;
    size_t k = 0;
    int rc;
    snprintf(path, sizeof path, "%s/scenefiles.err", tmp);
    snprintf(cmd, sizeof cmd, "%s %s 2>%s", bin, args, path);
    rc = system(cmd);
    err[0] = '\0';
    if ((f = fopen(path, "rb")) != NULL) {
        k = fread(err, 1, n - 1, f);
        fclose(f);
    }
    err[k] = '\0';
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* The unit cube [0,1]^3 as a bare OBJ: the camera frames it. */
static void test_default_camera(void)
{
    static const char cube[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\n"
                               "v 0 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\n"
                               "f 4 1 5 8\n";
    struct scene s;
    struct err e;
    double r = sqrt(3.0) / 2, d = r / sin(20 * 3.14159265358979323846 / 180);
    int rc = parse_scene_string(cube, "cube.obj", &s, &e);
    const struct err *w = err_warning_find(&s.warnings, "camera", NULL);
    TEST_ASSERT(rc == 0, "a bare OBJ is a scene: %s:%d: %s", e.file, e.line, e.msg);
    if (rc == 0) {
        TEST_ASSERT(s.has_camera && s.ntris == 12, "camera %d, %d triangles", s.has_camera,
                    s.ntris);
        TEST_NEAR(s.camera.look.x, 0.5, 1e-6, "look at the centre x");
        TEST_NEAR(s.camera.look.y, 0.5, 1e-6, "look at the centre y");
        TEST_NEAR(s.camera.look.z, 0.5, 1e-6, "look at the centre z");
        TEST_NEAR(s.camera.eye.x, 0.5, 1e-6, "eye x");
        TEST_NEAR(s.camera.eye.y, 0.5, 1e-6, "eye y");
        TEST_NEAR(s.camera.eye.z, 0.5 + d, 1e-5, "eye on +z at r / sin(fov/2)");
        TEST_ASSERT(s.camera.up.x == 0 && s.camera.up.y == 1 && s.camera.up.z == 0 &&
                        s.camera.fov_deg == 40,
                    "y up, 40 degrees");
        TEST_ASSERT(w && strncmp(w->msg, "no camera: using camera 0.5 0.5 3.03", 36) == 0,
                    "the warning gives the camera line: \"%s\"", w ? w->msg : "-");
    }
    scene_free(&s);
}

static void test_cli(void)
{
    char err[4096], args[2048], a[512], b[512];
    int rc;
    snprintf(args, sizeof args, "--quiet -o %s/box.png --iterations 1 --size 16x16 "
                                "tests/objscene/box.obj", tmp);
    rc = run(args, err, sizeof err);
    TEST_ASSERT(rc == 0, "mcpm box.obj renders: %d \"%.300s\"", rc, err);
    TEST_ASSERT(strstr(err, "tests/objscene/box.obj: warning: no camera: using camera ") != NULL,
                "says which camera: \"%s\"", err);
    snprintf(args, sizeof args, "--quiet -o %s/dark.png --iterations 1 tests/objscene/dark.obj",
             tmp);
    rc = run(args, err, sizeof err);
    TEST_ASSERT(rc == 2 && strstr(err, "\ntests/objscene/dark.obj: no light in the scene (") &&
                    strstr(err, "pointlight") && strstr(err, "Ke"),
                "no emitter: exit 2, how to add one: %d \"%.300s\"", rc, err);
    snprintf(args, sizeof args,
             "--quiet -o %s/nocam.png --iterations 1 --size 8x8 tests/objscene/nocamera.scene", tmp);
    rc = run(args, err, sizeof err);
    TEST_ASSERT(rc == 0 && strstr(err, "nocamera.scene: warning: no camera: using camera "),
                "a scene without a camera gets the default one: %d \"%.300s\"", rc, err);
    /* --camera equal to the scene's camera line: the same image */
    snprintf(a, sizeof a, "%s/cam_a.ppm", tmp);
    snprintf(b, sizeof b, "%s/cam_b.ppm", tmp);
    snprintf(args, sizeof args, "--quiet -o %s --iterations 1 --size 16x16 "
                                "tests/objscene/box_camera.scene", a);
    TEST_ASSERT(run(args, err, sizeof err) == 0, "box_camera.scene: \"%s\"", err);
    snprintf(args, sizeof args, "--quiet -o %s --iterations 1 --size 16x16 "
                                "--camera 0.5,0.5,2,0.5,0.5,-0.5,0,1,0,45 tests/objscene/box.obj", b);
    rc = run(args, err, sizeof err);
    TEST_ASSERT(rc == 0 && err[0] == '\0', "--camera: no camera warning: %d \"%.300s\"", rc, err);
    snprintf(args, sizeof args, "cmp -s %s %s", a, b);
    TEST_ASSERT(system(args) == 0, "--camera gives the scene's camera: %s and %s differ", a, b);
    snprintf(args, sizeof args, "--quiet -o %s --iterations 1 --size 16x16 "
                                "--camera 0.5,0.5,2,0.5,0.5,-0.5,0,1,0,45 tests/objscene/box_camera.scene", b);
    TEST_ASSERT(run(args, err, sizeof err) == 0, "--camera over a camera line: \"%s\"", err);
    snprintf(args, sizeof args, "cmp -s %s %s", a, b);
    TEST_ASSERT(system(args) == 0, "--camera overrides a scene's camera: same numbers, same image");
    rc = run("--camera 1,2,3 tests/objscene/box.obj", err, sizeof err);
    TEST_ASSERT(rc == 2 && strncmp(err, "mcpm: --camera '1,2,3': ", 24) == 0,
                "--camera with 3 numbers: %d \"%.200s\"", rc, err);
    rc = run("--camera 1,1,1,1,1,1,0,1,0,40 tests/objscene/box.obj", err, sizeof err);
    TEST_ASSERT(rc == 2 && strstr(err, "eye and look-at coincide"),
                "--camera eye = look: %d \"%.200s\"", rc, err);
}

int main(void)
{
    bin = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    test_default_camera();
    test_cli();
    return TEST_REPORT("scenefiles");
}
