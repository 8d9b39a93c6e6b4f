/* test_cli_fs.c -- the command line against the file system: no file is
 * touched that the user did not name (a 523-
 * character path cut into another file's name, a planted .tmp symlink, a
 * FIFO or device as output), unwritable or clashing outputs fail before
 * the render starts, a failed write leaves no half set of outputs, reads
 * refuse devices, FIFOs and over-limit files at once, long include paths
 * work, out of memory exits 1, and SIGINT or SIGTERM at any moment of the
 * start-up leaves no temporary.  Each check failed on the code before
 * src/io.c.  Runs $MCPM_BIN (default build/mcpm) with scratch files in
 * $MCPM_TMP; every run of the binary has a time limit, so a regression
 * that renders or blocks fails instead of hanging the suite. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "img.h"
#include "test.h"

static const char *bin, *tmp;

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* Read a whole (small) file into buf; returns its length or -1. */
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

/* Run $MCPM_BIN with the NULL-terminated arguments after `limit`, stdout and stderr
 * into errf.  The child is killed after `limit` seconds, so a regression
 * that renders (or blocks on a FIFO) fails the check instead of hanging the
 * suite: -2 then, else the exit status. */
static int fs_run(int limit, const char *errf, ...)
{
    const char *argv[40];
    struct timespec ts = {0, 20000000L};
    va_list ap;
    pid_t pid;
    int n = 1, status, k;
    argv[0] = bin;
    va_start(ap, errf);
    while (n < 39 && (argv[n] = va_arg(ap, const char *)) != NULL)
        n++;
    va_end(ap);
    argv[n] = NULL;
    pid = fork();
    if (pid == 0) { /* stdout too: a /dev/null stdout would make fs_null a stream */
        if (!freopen(errf, "w", stderr) || dup2(2, 1) < 0)
            _exit(98);
        execv(bin, (char *const *)argv);
        _exit(99);
    }
    for (k = 0; k < limit * 50; k++) {
        if (waitpid(pid, &status, WNOHANG) == pid)
            return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        nanosleep(&ts, NULL);
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return -2;
}

/* mcpm temporaries (".NAME.mcpm-PID-K.tmp") in folder d. */
static int fs_temps(const char *d)
{
    DIR *h = opendir(d);
    struct dirent *de;
    int n = 0;
    if (!h)
        return -1;
    while ((de = readdir(h)) != NULL)
        n += de->d_name[0] == '.' && strstr(de->d_name, ".mcpm-") != NULL;
    closedir(h);
    return n;
}

static int fs_kind(const char *path, mode_t kind)
{
    struct stat st;
    return lstat(path, &st) == 0 && (st.st_mode & S_IFMT) == kind;
}

/* Seconds a run may take before it counts as hung (generous: sanitizer and
 * emulated builds are slow, and a regression costs this much per case). */
#ifndef FS_LIMIT
#define FS_LIMIT 60
#endif

/* The arguments of a render that would take ten minutes if it started. */
#define FS_LONG "--quiet", "--size", "64x64", "--iterations", "100000000", "--time", "600"
/* ... and of one that takes a moment, for the checks on what gets written. */
#define FS_SHORT "--quiet", "--size", "8x8", "--iterations", "1"

/* A 523-character --stats path whose first 519 characters name another
 * file: the old 520-byte temporary-name buffer truncated the one into the
 * other, overwrote that file and then deleted it. */
static void test_fs_long_path(void)
{
    char victim[1024], longp[1100], out[1024], errf[1024], msg[8192], buf[64];
    size_t L, rem, k, n = 255;
    snprintf(victim, sizeof victim, "%s/fslong", tmp);
    mkdir(victim, 0777);
    L = strlen(victim);
    if (L + 2 + n > 519) {
        printf("# skipped the 523-character path test: MCPM_TMP is too long\n");
        return;
    }
    rem = 519 - L - 1 - n; /* characters of padding folders, "/" included */
    if (rem == 1) {
        n--;
        rem++;
    }
    while (rem > 0) {
        k = rem - 1 > 200 ? 200 : rem - 1;
        if (rem - (k + 1) == 1)
            k--;
        L = strlen(victim);
        victim[L] = '/';
        memset(victim + L + 1, 'd', k);
        victim[L + 1 + k] = '\0';
        mkdir(victim, 0777);
        rem -= k + 1;
    }
    L = strlen(victim);
    victim[L] = '/';
    memset(victim + L + 1, 'v', n);
    victim[L + 1 + n] = '\0';
    snprintf(longp, sizeof longp, "%sabcd", victim);
    snprintf(errf, sizeof errf, "%s/fs_err.txt", tmp);
    write_file(victim, "precious\n");
    TEST_ASSERT(strlen(victim) == 519 && strlen(longp) == 523, "path lengths %lu, %lu",
                (unsigned long)strlen(victim), (unsigned long)strlen(longp));
    snprintf(out, sizeof out, "%s/fs_long.pfm", tmp);
    TEST_ASSERT(fs_run(FS_LIMIT, errf, FS_SHORT, "--stats", longp, "-o", out, "scenes/cornell.scene",
                       (char *)NULL) == 1,
                "an over-long --stats path fails");
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(strstr(msg, "--stats") && strstr(msg, "too long"),
                "the error names --stats and says why (%.300s)", msg);
    TEST_ASSERT(slurp(victim, buf, sizeof buf) > 0 && strcmp(buf, "precious\n") == 0,
                "the file named by the 519-character prefix is untouched");
    remove(victim);
}

/* out.pfm.tmp planted as a symlink to a victim: never followed. */
static void test_fs_planted_tmp(void)
{
    char out[1024], link[1100], victim[1024], errf[1024], buf[64];
    struct img im;
    struct err e;
    int rc;
    snprintf(out, sizeof out, "%s/fs_out.pfm", tmp);
    snprintf(link, sizeof link, "%s.tmp", out);
    snprintf(victim, sizeof victim, "%s/fs_victim.txt", tmp);
    snprintf(errf, sizeof errf, "%s/fs_err.txt", tmp);
    write_file(victim, "precious\n");
    remove(out);
    remove(link);
    TEST_ASSERT(symlink("fs_victim.txt", link) == 0, "planted %s", link);
    rc = fs_run(FS_LIMIT, errf, "--quiet", "--size", "8x8", "--iterations", "1", "-o", out,
                "scenes/cornell.scene", (char *)NULL);
    TEST_ASSERT(rc == 0, "render beside a planted .tmp symlink (got %d)", rc);
    TEST_ASSERT(slurp(victim, buf, sizeof buf) > 0 && strcmp(buf, "precious\n") == 0,
                "the symlink's target is untouched");
    TEST_ASSERT(img_read_pfm(out, &im, &e) == 0 && im.w == 8, "the image was written");
    img_free(&im);
    remove(link);
}

/* --stats onto a FIFO and onto a symlink to /dev/null: refused, the node
 * left as it was.  The device is reached through a link in the scratch
 * folder, so not even a regression can replace the real /dev/null. */
static void test_fs_special_outputs(void)
{
    char p[1024], out[1024], errf[1024], msg[8192];
    int rc;
    snprintf(errf, sizeof errf, "%s/fs_err.txt", tmp);
    snprintf(p, sizeof p, "%s/fs_fifo.txt", tmp);
    remove(p);
    TEST_ASSERT(mkfifo(p, 0644) == 0, "mkfifo");
    snprintf(out, sizeof out, "%s/fs_special.pfm", tmp);
    rc = fs_run(FS_LIMIT, errf, FS_SHORT, "-o", out, "--stats", p, "scenes/cornell.scene", (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 1 && strstr(msg, "--stats") && strstr(msg, "FIFO"),
                "--stats FIFO refused (got %d: %.300s)", rc, msg);
    TEST_ASSERT(fs_kind(p, S_IFIFO), "the FIFO is still a FIFO");
    remove(p);
    snprintf(p, sizeof p, "%s/fs_null", tmp);
    remove(p);
    TEST_ASSERT(symlink("/dev/null", p) == 0, "symlink to /dev/null");
    rc = fs_run(FS_LIMIT, errf, FS_SHORT, "-o", out, "--stats", p, "scenes/cornell.scene", (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 1 && strstr(msg, "device"), "--stats onto /dev/null refused (got %d: %.300s)",
                rc, msg);
    TEST_ASSERT(fs_kind(p, S_IFLNK), "the link is still a link");
    remove(p);
}

/* Outputs that cannot be written are found before the render starts (a
 * ten-minute render killed after a minute fails these), and two outputs
 * naming one file are an error. */
static void test_fs_before_render(void)
{
    char d[1024], plain[1024], under[1100], a[1200], b[1200], errf[1024], msg[8192];
    int rc;
    snprintf(errf, sizeof errf, "%s/fs_err.txt", tmp);
    snprintf(d, sizeof d, "%s/fs_dir.pfm", tmp);
    mkdir(d, 0777);
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", d, "scenes/cornell.scene", (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 1 && strstr(msg, "-o") && strstr(msg, "directory"),
                "a directory as -o is refused at once (got %d: %.300s)", rc, msg);
    TEST_ASSERT(fs_kind(d, S_IFDIR), "the directory is left alone");
    snprintf(plain, sizeof plain, "%s/fs_plain", tmp);
    write_file(plain, "x");
    snprintf(under, sizeof under, "%s/x.pfm", plain);
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", under, "scenes/cornell.scene", (char *)NULL);
    TEST_ASSERT(rc == 1, "an unwritable -o fails before rendering (got %d)", rc);
    snprintf(a, sizeof a, "%s=caustic", under);
    snprintf(b, sizeof b, "%s/fs_ok.pfm", tmp);
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", b, "--aov", a, "scenes/cornell.scene", (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 1 && strstr(msg, "--aov"), "an unwritable --aov fails before rendering (got %d: %.300s)",
                rc, msg);
    snprintf(a, sizeof a, "%s/fs_same.pfm", tmp);
    snprintf(b, sizeof b, "%s/./fs_same.pfm", tmp);
    remove(a);
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", a, "--stats", a, "scenes/cornell.scene", (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 2 && strstr(msg, "same file"), "-o and --stats naming one file (got %d: %.300s)",
                rc, msg);
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", a, "--stats", b, "scenes/cornell.scene", (char *)NULL);
    TEST_ASSERT(rc == 2, "... also spelt x and ./x (got %d)", rc);
    snprintf(a, sizeof a, "%s/fs_same.pfm=caustic", tmp);
    snprintf(b, sizeof b, "%s/./fs_same.pfm=ES*DL", tmp);
    snprintf(d, sizeof d, "%s/fs_ok.pfm", tmp);
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", d, "--aov", a, "--aov", b, "scenes/cornell.scene",
                (char *)NULL);
    TEST_ASSERT(rc == 2, "two --aov naming one file (got %d)", rc);
    snprintf(a, sizeof a, "%s/fs_same.pfm", tmp);
    TEST_ASSERT(!exists(a), "nothing written");
    /* an output onto the scene itself would replace the input */
    snprintf(a, sizeof a, "%s/fs_self.scene", tmp);
    write_file(a, "camera 0 0 5 0 0 0 0 1 0 45\nmaterial m diffuse 0.5 0.5 0.5\nuse m\n"
                  "sphere 0 0 0 1\npointlight 0 3 3 10 10 10\n");
    snprintf(b, sizeof b, "%s/./fs_self.scene", tmp);
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", d, "--stats", b, a, (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 2 && strstr(msg, "is the scene file"),
                "--stats onto the scene file (got %d: %.300s)", rc, msg);
    TEST_ASSERT(slurp(a, msg, sizeof msg) > 0 && strncmp(msg, "camera", 6) == 0,
                "the scene is unchanged");
}

/* An output whose folder vanishes during the render: the image, the other
 * AOVs and the stats are not written either (no half set), exit 1, and the
 * message names the file.  The folder goes once the pass summary shows the
 * render has begun; SIGINT then makes it finish and write. */
static void test_fs_no_half_set(void)
{
    char d[1024], aov[1100], out[1024], st[1024], errf[1024], msg[8192];
    pid_t pid;
    int status = 0, code, k;
    struct timespec ts = {0, 20000000L};
    snprintf(d, sizeof d, "%s/fs_gone", tmp);
    mkdir(d, 0777);
    snprintf(aov, sizeof aov, "%s/a.pfm=caustic", d);
    snprintf(out, sizeof out, "%s/fs_half.pfm", tmp);
    snprintf(st, sizeof st, "%s/fs_half.txt", tmp);
    snprintf(errf, sizeof errf, "%s/fs_half_err.txt", tmp);
    remove(out);
    remove(st);
    remove(errf);
    pid = fork();
    if (pid == 0) {
        if (!freopen(errf, "w", stderr))
            _exit(98);
        execl(bin, bin, "--size", "16x16", "--iterations", "100000000", "--time", "600", "-o", out,
              "--stats", st, "--aov", aov, "scenes/cornell.scene", (char *)NULL);
        _exit(99);
    }
    msg[0] = '\0';
    for (k = 0; k < 3000 && !strstr(msg, "passes:"); k++) {
        nanosleep(&ts, NULL);
        slurp(errf, msg, sizeof msg);
    }
    TEST_ASSERT(rmdir(d) == 0, "AOV folder removed while rendering");
    kill(pid, SIGINT);
    waitpid(pid, &status, 0);
    code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(code == 1, "a failed AOV write exits 1 (got %d)", code);
    TEST_ASSERT(strstr(msg, "a.pfm") != NULL, "the message names the AOV (%.300s)", msg);
    TEST_ASSERT(!exists(out) && !exists(st), "no half set: neither the image nor the stats");
}

/* Scene, OBJ and MTL reads: /dev/zero, a FIFO, a 1 GiB + 1 sparse file --
 * all refused at once with a message naming the file (a FIFO that blocked
 * or a device read to 2 GiB would run into fs_run's time limit). */
static void test_fs_reads(void)
{
    static const struct {
        const char *scene_line, *where, *expect;
    } cases[] = {
        {"include fs_zero.obj", "fs_read.scene:2:", "fs_zero.obj': a character device"},
        {"include fs_fifo.obj", "fs_read.scene:2:", "fs_fifo.obj': a FIFO"},
        {"include fs_mtl.obj", "fs_mtl.obj:1:", "'/dev/zero': a character device"},
        {"include fs_big.obj", "fs_read.scene:2:", "fs_big.obj' is too large: 1073741825 bytes"},
    };
    char p[1024], sc[1024], out[1024], errf[1024], msg[8192], text[256];
    size_t i;
    int rc, fd;
    snprintf(errf, sizeof errf, "%s/fs_err.txt", tmp);
    snprintf(p, sizeof p, "%s/fs_zero.obj", tmp);
    remove(p);
    TEST_ASSERT(symlink("/dev/zero", p) == 0, "symlink to /dev/zero");
    snprintf(p, sizeof p, "%s/fs_fifo.obj", tmp);
    remove(p);
    TEST_ASSERT(mkfifo(p, 0644) == 0, "mkfifo");
    snprintf(p, sizeof p, "%s/fs_mtl.obj", tmp);
    write_file(p, "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    snprintf(p, sizeof p, "%s/fs_big.obj", tmp);
    fd = open(p, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    TEST_ASSERT(fd >= 0 && ftruncate(fd, ((off_t)1 << 30) + 1) == 0, "sparse 1 GiB + 1 file");
    if (fd >= 0)
        close(fd);
    snprintf(sc, sizeof sc, "%s/fs_read.scene", tmp);
    snprintf(out, sizeof out, "%s/fs_never.pfm", tmp);
    remove(out);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        snprintf(text, sizeof text, "camera 0 0 5 0 0 0 0 1 0 45\n%s\n", cases[i].scene_line);
        write_file(sc, text);
        rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", out, sc, (char *)NULL);
        slurp(errf, msg, sizeof msg);
        TEST_ASSERT(rc == 2 && strstr(msg, cases[i].expect) && strstr(msg, cases[i].where),
                    "'%s' refused at once (got %d: %.300s)", cases[i].scene_line, rc, msg);
    }
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", out, "/dev/zero", (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 2 && strstr(msg, "'/dev/zero': a character device"),
                "/dev/zero as the scene refused at once (got %d: %.300s)", rc, msg);
    snprintf(p, sizeof p, "%s/fs_fifo.obj", tmp);
    rc = fs_run(FS_LIMIT, errf, FS_LONG, "-o", out, p, (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 2 && strstr(msg, "a FIFO"), "a FIFO as the scene refused at once (got %d: %.300s)",
                rc, msg);
    remove(p);
    snprintf(p, sizeof p, "%s/fs_big.obj", tmp);
    remove(p);
    TEST_ASSERT(!exists(out), "nothing written");
}

/* Include and mtllib paths have no fixed-size buffer either: an .obj and
 * its .mtl reached through a 600-character relative path load and render
 * (they were refused as "too long" past 511 characters). */
static void test_fs_long_include(void)
{
    char d[1024], rel[1024], p[1200], sc[1024], out[1024], errf[1024], msg[8192], text[1400];
    size_t n = 0;
    int rc;
    snprintf(d, sizeof d, "%s", tmp);
    rel[0] = '\0';
    while (n < 600) { /* 3 folders of 199 characters + "m.obj" */
        size_t L = strlen(d), R = strlen(rel);
        d[L] = rel[R] = '/';
        memset(d + L + 1, 'i', 199);
        memcpy(rel + R + (R ? 1 : 0), d + L + 1, 199);
        d[L + 200] = '\0';
        rel[R + (R ? 1 : 0) + 199] = '\0';
        mkdir(d, 0777);
        n = strlen(rel) + 6;
    }
    snprintf(p, sizeof p, "%s/m.mtl", d);
    write_file(p, "newmtl white\nKd 0.8 0.8 0.8\nnewmtl light\nKd 0 0 0\nKe 20 20 20\n");
    snprintf(p, sizeof p, "%s/m.obj", d);
    write_file(p, "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nusemtl white\nf 1 2 3\n"
                  "v -1 -1 3\nv 0 1 3\nv 1 -1 3\nusemtl light\nf 4 5 6\n");
    snprintf(sc, sizeof sc, "%s/fs_longinc.scene", tmp);
    snprintf(text, sizeof text, "camera 0 0 2 0 0 0 0 1 0 60\ninclude %s/m.obj\n", rel);
    write_file(sc, text);
    snprintf(out, sizeof out, "%s/fs_longinc.pfm", tmp);
    snprintf(errf, sizeof errf, "%s/fs_err.txt", tmp);
    remove(out);
    rc = fs_run(FS_LIMIT, errf, FS_SHORT, "-o", out, sc, (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 0 && exists(out), "a %lu-character include path loads (got %d: %.300s)",
                (unsigned long)(strlen(rel) + 6), rc, msg);
    /* a scene whose own path is that long resolves its includes from its
     * real folder (a 512-byte name buffer used to cut the folder short) */
    snprintf(p, sizeof p, "%s/s.scene", d);
    write_file(p, "camera 0 0 2 0 0 0 0 1 0 60\ninclude m.obj\n");
    remove(out);
    rc = fs_run(FS_LIMIT, errf, FS_SHORT, "-o", out, p, (char *)NULL);
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(rc == 0 && exists(out), "a %lu-character scene path includes beside itself (got %d: %.300s)",
                (unsigned long)strlen(p), rc, msg);
}

/* Out of memory is a runtime failure (exit 1), not bad input (2), and says
 * how much it asked for: a 16384x16384 render under a 1 GiB address-space
 * limit cannot get its pixel sums.  Skipped under AddressSanitizer, whose
 * shadow memory cannot live under such a limit. */
static void test_fs_out_of_memory(void)
{
#if defined(__SANITIZE_ADDRESS__)
#define FS_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FS_ASAN 1
#endif
#endif
#ifdef FS_ASAN
    printf("# skipped the out-of-memory test under AddressSanitizer\n");
#else
    char out[1024], errf[1024], msg[8192];
    struct rlimit rl;
    pid_t pid;
    int status = 0, code;
    snprintf(out, sizeof out, "%s/fs_oom.pfm", tmp);
    snprintf(errf, sizeof errf, "%s/fs_oom.txt", tmp);
    pid = fork();
    if (pid == 0) {
        rl.rlim_cur = rl.rlim_max = (rlim_t)1 << 30;
        if (setrlimit(RLIMIT_AS, &rl) != 0 || !freopen(errf, "w", stderr))
            _exit(98);
        execl(bin, bin, "--quiet", "--size", "16384x16384", "-o", out, "scenes/cornell.scene",
              (char *)NULL);
        _exit(99);
    }
    waitpid(pid, &status, 0);
    code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    slurp(errf, msg, sizeof msg);
    TEST_ASSERT(code == 1, "out of memory exits 1 (got %d: %.300s)", code, msg);
    TEST_ASSERT(strstr(msg, "out of memory") && strstr(msg, " bytes"),
                "... and says how much it tried to allocate (%.300s)", msg);
    TEST_ASSERT(!exists(out), "... and writes nothing");
#endif
}

/* Microseconds on the monotonic clock. */
static double fs_usec(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec * 1e-3;
}

/* Start mcpm with argv (stderr to /dev/null) and return its pid once it
 * has exec'd: the pipe's write end is close-on-exec, so read() returns 0
 * at the exec.  -1 on failure. */
static pid_t fs_spawn(const char **argv)
{
    int fd[2], flags;
    char c;
    pid_t pid;
    if (pipe(fd) != 0)
        return -1;
    flags = fcntl(fd[1], F_GETFD);
    fcntl(fd[1], F_SETFD, flags | FD_CLOEXEC);
    pid = fork();
    if (pid == 0) {
        close(fd[0]);
        if (!freopen("/dev/null", "w", stderr))
            _exit(98);
        execv(bin, (char *const *)argv);
        _exit(99);
    }
    close(fd[1]);
    while (pid > 0 && read(fd[0], &c, 1) < 0 && errno == EINTR)
        ;
    close(fd[0]);
    return pid;
}

/* SIGINT or SIGTERM at a random moment of the start-up: no temporary may
 * be left.  Each run names 19 outputs (-o, 16 AOVs, --variance, --stats),
 * so the moment their writability is checked -- a temporary created and
 * removed per output -- is a wide target, and a missing scene, so a run
 * ends right after it (exit 2; 130 when the signal came first; killed by
 * it before the handler).  The delays after the exec are uniform in
 * [0, T], T the time from exec to exit of such a run, so they span that
 * moment on any machine and build.  200 runs, 50 with MCPM_TEST_QUICK. */
static void test_fs_early_signal(void)
{
    static const char *const head[] = {"--quiet", "--size", "16x16", "--iterations", "1",
                                       "--threads", "1"};
    char d[1024], sc[1100], arg[19][1100];
    const char *argv[48];
    int i, n = 0, runs = getenv("MCPM_TEST_QUICK") ? 50 : 200, bad = 0, status;
    unsigned long long lcg = 12345;
    double t0, span;
    pid_t pid;
    snprintf(d, sizeof d, "%s/fs_sig", tmp);
    mkdir(d, 0777);
    argv[n++] = bin;
    for (i = 0; i < 7; i++)
        argv[n++] = head[i];
    for (i = 0; i < 19; i++) {
        if (i == 0)
            snprintf(arg[i], sizeof arg[i], "%s/o.pfm", d);
        else if (i <= 16)
            snprintf(arg[i], sizeof arg[i], "%s/a%d.pfm=caustic", d, i);
        else
            snprintf(arg[i], sizeof arg[i], "%s/%s", d, i == 17 ? "v.pfm" : "s.txt");
        argv[n++] = i == 0 ? "-o" : i <= 16 ? "--aov" : i == 17 ? "--variance" : "--stats";
        argv[n++] = arg[i];
    }
    snprintf(sc, sizeof sc, "%s/no such scene", d);
    argv[n] = sc;
    argv[n + 1] = NULL;
    for (i = 0, span = 1e9; i < 3; i++) { /* the fastest of three: the least disturbed */
        t0 = fs_usec();
        pid = fs_spawn(argv);
        TEST_ASSERT(pid > 0 && waitpid(pid, &status, 0) == pid && WIFEXITED(status) &&
                        WEXITSTATUS(status) == 2,
                    "a missing scene exits 2 after the output checks");
        span = fs_usec() - t0 < span ? fs_usec() - t0 : span;
    }
    for (i = 0; i < runs; i++) {
        struct timespec ts;
        double wait;
        lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
        wait = span * (double)(lcg >> 11) / 9007199254740992.0;
        ts.tv_sec = 0;
        ts.tv_nsec = (long)(wait * 1e3);
        if ((pid = fs_spawn(argv)) <= 0) {
            bad++;
            continue;
        }
        nanosleep(&ts, NULL);
        kill(pid, i % 2 ? SIGTERM : SIGINT);
        waitpid(pid, &status, 0);
        if (!(WIFSIGNALED(status) || (WIFEXITED(status) && (WEXITSTATUS(status) == 130 ||
                                                             WEXITSTATUS(status) == 2))))
            bad++;
    }
    TEST_ASSERT(bad == 0, "%d of %d runs neither died of the signal nor exited 130 or 2", bad, runs);
    TEST_ASSERT(fs_temps(d) == 0, "%d temporaries left by %d runs signalled within %.0f us of exec",
                fs_temps(d), runs, span);
}

int main(void)
{
    bin = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    mkdir(tmp, 0777);
    if (!exists(bin)) {
        printf("FAIL: no binary at %s\n", bin);
        return 1;
    }
    test_fs_long_path();
    test_fs_planted_tmp();
    test_fs_special_outputs();
    test_fs_before_render();
    test_fs_no_half_set();
    test_fs_reads();
    test_fs_long_include();
    test_fs_out_of_memory();
    test_fs_early_signal();
    return TEST_REPORT("cli_fs");
}
