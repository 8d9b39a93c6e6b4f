/* test_cli_stream.c -- outputs on a stream.  "-" is standard output for
 * every output option; an image written there has exactly the bytes of the
 * same image written to a file (PFM, PPM, PNG); two outputs on one stream
 * are refused (exit 2); the stream is written only once the file outputs
 * are in place.  Then, in a private mount namespace with a tmpfs over /dev
 * (never the machine's own /dev: a regression would replace its
 * /dev/stdout), /dev/stdout, /dev/stderr and /dev/fd/1 go straight to the
 * stream they name, /dev/null is written in place, a missing name under
 * /dev is refused, and nothing is ever created in or renamed into /dev.
 * The namespace part needs root (CAP_SYS_ADMIN) and Linux; elsewhere it is
 * skipped with a message.  Runs $MCPM_BIN with scratch files in
 * $MCPM_TMP/stream; every run has a time limit. */
#ifdef __linux__
#define _GNU_SOURCE /* makedev */
#include <linux/sched.h> /* CLONE_NEWNS; <sched.h> is mcpm's src/sched.h under -Isrc */
#include <sys/mount.h>
#include <sys/sysmacros.h>
int unshare(int flags); /* glibc's, declared by the <sched.h> that -Isrc hides */
#endif
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "test.h"

#define ST_LIMIT 60 /* seconds a run may take before it counts as hung */
#define ST_SHORT "--quiet", "--size", "8x8", "--iterations", "1"

static char bin[4096], scene[4096], dir[4096];

static void at(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", dir, name);
}

/* The whole file into a malloc'd buffer (*n bytes); NULL if unreadable. */
static char *slurp(const char *path, long *n)
{
    FILE *f = fopen(path, "rb");
    char *b = NULL;
    long cap = 0, k;
    *n = 0;
    if (!f)
        return NULL;
    for (;;) {
        char *nb = realloc(b, (size_t)(cap = cap * 2 + 65536) + 1);
        if (!nb)
            break;
        b = nb;
        k = (long)fread(b + *n, 1, (size_t)(cap - *n), f);
        *n += k;
        if (*n < cap)
            break;
    }
    fclose(f);
    if (b)
        b[*n] = '\0';
    return b;
}

/* 1 if the two files hold the same, non-empty bytes. */
static int same_bytes(const char *a, const char *b)
{
    long na, nb;
    char *x = slurp(a, &na), *y = slurp(b, &nb);
    int same = x && y && na > 0 && na == nb && memcmp(x, y, (size_t)na) == 0;
    free(x);
    free(y);
    return same;
}

static int has_text(const char *path, const char *text)
{
    long n;
    char *b = slurp(path, &n);
    int has = b && strstr(b, text) != NULL;
    free(b);
    return has;
}

/* Entries of folder d other than . and ..; with `mcpm` set, only those
 * that look like mcpm's temporaries or a file named "-". */
static int entries(const char *d, int mcpm)
{
    DIR *h = opendir(d);
    struct dirent *de;
    int n = 0;
    if (!h)
        return -1;
    while ((de = readdir(h)) != NULL) {
        if (strcmp(de->d_name, ".") == 0 || strcmp(de->d_name, "..") == 0)
            continue;
        n += !mcpm || strstr(de->d_name, ".mcpm-") || strcmp(de->d_name, "-") == 0;
    }
    closedir(h);
    return n;
}

/* Run mcpm in the scratch folder with stdout into outf and stderr into
 * errf (the same file may be given twice); the arguments are
 * NULL-terminated.  The exit status, -1 if signalled, -2 if killed
 * after ST_LIMIT seconds. */
static int run(const char *outf, const char *errf, ...)
{
    const char *argv[40];
    struct timespec ts = {0, 10000000L};
    va_list ap;
    pid_t pid;
    int n = 1, status, k;
    argv[0] = bin;
    va_start(ap, errf);
    while (n < 39 && (argv[n] = va_arg(ap, const char *)) != NULL)
        n++;
    va_end(ap);
    argv[n] = NULL;
    fflush(stdout);
    pid = fork();
    if (pid == 0) {
        int o = open(outf, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int e = open(errf, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (o < 0 || e < 0 || dup2(o, 1) < 0 || dup2(e, 2) < 0 || chdir(dir) != 0)
            _exit(98);
        execv(bin, (char *const *)argv);
        _exit(99);
    }
    for (k = 0; k < ST_LIMIT * 100; k++) {
        if (waitpid(pid, &status, WNOHANG) == pid)
            return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        nanosleep(&ts, NULL);
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return -2;
}

/* One run with `opt val` on standard output, the other outputs of run A
 * (-o, --aov, --variance) to scratch files: the stream must hold the bytes
 * of ref. */
static void stream_case(const char *o, const char *aov, const char *var, const char *ref)
{
    char out[4200], err[4200], r[4200];
    int rc;
    at(out, sizeof out, "stdout.bin");
    at(err, sizeof err, "stderr.txt");
    at(r, sizeof r, ref);
    rc = run(out, err, ST_SHORT, "-o", o, "--aov", aov, "--variance", var, scene, (char *)NULL);
    TEST_ASSERT(rc == 0 && same_bytes(out, r), "-o %s --aov %s --variance %s: the bytes of %s (got %d)",
                o, aov, var, ref, rc);
}

/* Each image option onto "-" with a FORMAT: prefix gives the bytes of the
 * same image written to a file of that format; --stats - the stats.  PPM
 * and PNG on -o are left out with MCPM_TEST_QUICK. */
static void test_stream_images(void)
{
    char out[4200], err[4200], ref[4200];
    int rc, rs, i;
    at(out, sizeof out, "stdout.bin");
    at(err, sizeof err, "stderr.txt");
    rc = run(out, err, ST_SHORT, "-o", "ref.pfm", "--aov", "ref_a.pfm=caustic", "--variance",
             "ref_v.ppm", "--stats", "-", scene, (char *)NULL);
    TEST_ASSERT(rc == 0 && has_text(out, "algo=hybrid\n") && has_text(out, "\nreal="),
                "--stats - writes the stats to standard output (got %d)", rc);
    stream_case("pfm:-", "s_a.pfm=caustic", "s_v.ppm", "ref.pfm");
    stream_case("s.pfm", "pfm:-=caustic", "s_v.ppm", "ref_a.pfm");
    stream_case("s.pfm", "s_a.pfm=caustic", "ppm:-", "ref_v.ppm");
    for (i = 0; i < 2 && !getenv("MCPM_TEST_QUICK"); i++) {
        const char *file = i ? "ref.png" : "ref.ppm", *stream = i ? "PNG:-" : "ppm:-";
        at(ref, sizeof ref, file);
        rc = run(err, err, ST_SHORT, "-o", file, scene, (char *)NULL);
        rs = run(out, err, ST_SHORT, "-o", stream, scene, (char *)NULL);
        TEST_ASSERT(rc == 0 && rs == 0 && same_bytes(out, ref), "-o %s: the bytes of %s (got %d, %d)",
                    stream, file, rs, rc);
    }
    TEST_ASSERT(entries(dir, 1) == 0, "no file named '-' and no temporary left");
}

/* Two outputs on one stream, and an image on a stream without a format,
 * are bad input: exit 2, nothing written. */
static void test_stream_refused(void)
{
    char out[4200], err[4200];
    long n;
    char *b;
    int rc;
    at(out, sizeof out, "stdout.bin");
    at(err, sizeof err, "stderr.txt");
    rc = run(out, err, ST_SHORT, "-o", "pfm:-", "--stats", "-", scene, (char *)NULL);
    b = slurp(out, &n);
    TEST_ASSERT(rc == 2 && has_text(err, "same file") && n == 0,
                "-o pfm:- with --stats - is refused (got %d, %ld bytes out)", rc, n);
    free(b);
    rc = run(out, err, ST_SHORT, "-o", "-", scene, (char *)NULL);
    TEST_ASSERT(rc == 2 && has_text(err, "pfm:-"), "-o - without a format: exit 2 naming pfm:- (got %d)",
                rc);
    TEST_ASSERT(entries(dir, 1) == 0, "no file named '-' and no temporary left");
}

/* --preview rewrites the files only: a stream gets the final image once.
 * Four single-thread iterations of tens of milliseconds each (50000
 * photons) cross the 0.01 s preview period between every two. */
static void test_stream_preview(void)
{
    char out[4200], err[4200], ref[4200], aov[4200];
    int rc, rf;
    at(out, sizeof out, "stdout.bin");
    at(err, sizeof err, "stderr.txt");
    at(ref, sizeof ref, "ref4.pfm");
    at(aov, sizeof aov, "prev_a.pfm=caustic");
    rf = run(err, err, "--quiet", "--size", "8x8", "--threads", "1", "--iterations", "4", "-o", ref,
             scene, (char *)NULL);
    rc = run(out, err, "--quiet", "--size", "8x8", "--threads", "1", "--iterations", "4",
             "--preview", "0.01", "-o", "pfm:-", "--aov", aov, scene, (char *)NULL);
    TEST_ASSERT(rc == 0 && rf == 0 && same_bytes(out, ref),
                "--preview with -o pfm:-: one image on the stream, the final one (got %d, %d)", rc, rf);
}

/* The stream is written last: when its first byte can be read, the file
 * outputs are in place.  The image (128x128 PFM, 196 KB) is larger than
 * a pipe holds (64 KB on Linux), and the test reads one byte, so an mcpm
 * that wrote the stream first would still be blocked on it, files not yet
 * renamed. */
static void test_stream_last(void)
{
    char st[4200], aov[4200], aovarg[4300], err[4200], c;
    int fd[2], status = 0, first;
    long n;
    pid_t pid;
    at(st, sizeof st, "last_stats.txt");
    at(aov, sizeof aov, "last_aov.pfm");
    snprintf(aovarg, sizeof aovarg, "%s=caustic", aov);
    at(err, sizeof err, "stderr.txt");
    remove(st);
    remove(aov);
    TEST_ASSERT(pipe(fd) == 0, "pipe");
    fflush(stdout);
    pid = fork();
    if (pid == 0) {
        int e = open(err, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (e < 0 || dup2(fd[1], 1) < 0 || dup2(e, 2) < 0 || chdir(dir) != 0)
            _exit(98);
        close(fd[0]);
        execl(bin, bin, "--quiet", "--size", "128x128", "--iterations", "1", "--spp", "1", "-o",
              "pfm:-", "--stats", st, "--aov", aovarg, scene, (char *)NULL);
        _exit(99);
    }
    close(fd[1]);
    first = (int)read(fd[0], &c, 1);
    TEST_ASSERT(first == 1 && c == 'P', "the stream starts with the PFM header");
    TEST_ASSERT(has_text(st, "algo=") && entries(dir, 1) == 0,
                "when the stream's first byte arrives, the stats file is in place");
    free(slurp(aov, &n));
    TEST_ASSERT(n > 128 * 128 * 12, "... and so is the AOV file (%ld bytes)", n);
    while (read(fd[0], aovarg, sizeof aovarg) > 0)
        ;
    close(fd[0]);
    waitpid(pid, &status, 0);
    TEST_ASSERT(WIFEXITED(status) && WEXITSTATUS(status) == 0, "exit 0 (status %d)", status);
}

#ifdef __linux__
/* The namespace child: a tmpfs over /dev holding only stdout, stderr,
 * fd (links into /proc/self/fd) and null.  Returns 0 only when /dev is
 * verified to be the new, empty tmpfs, so no run below can reach the
 * machine's /dev. */
static int ns_setup(void)
{
    struct stat before, after;
    if (unshare(CLONE_NEWNS) != 0) {
        printf("# skipped the /dev checks: unshare(CLONE_NEWNS): %s (needs root)\n",
               strerror(errno));
        return 1;
    }
    if (mount("none", "/", NULL, MS_REC | MS_PRIVATE, NULL) != 0 || stat("/dev", &before) != 0 ||
        mount("mcpm-test", "/dev", "tmpfs", 0, "size=1m,mode=755") != 0 ||
        stat("/dev", &after) != 0 || after.st_dev == before.st_dev || entries("/dev", 0) != 0) {
        printf("FAIL %s:%d: no private tmpfs over /dev: %s; the /dev checks did not run\n",
               __FILE__, __LINE__, strerror(errno));
        return -1;
    }
    if (symlink("/proc/self/fd/1", "/dev/stdout") || symlink("/proc/self/fd/2", "/dev/stderr") ||
        symlink("/proc/self/fd", "/dev/fd") ||
        mknod("/dev/null", S_IFCHR | 0666, makedev(1, 3)) != 0) {
        printf("FAIL %s:%d: populating the private /dev: %s\n", __FILE__, __LINE__,
               strerror(errno));
        return -1;
    }
    return 0;
}

static int is_link_to(const char *path, const char *to)
{
    char buf[256];
    ssize_t n = readlink(path, buf, sizeof buf - 1);
    if (n < 0)
        return 0;
    buf[n] = '\0';
    return strcmp(buf, to) == 0;
}

/* The checks inside the namespace: the standard streams by their /dev
 * names, /dev/null, a missing /dev name, and /dev left as it was. */
static void ns_checks(void)
{
    char log[4200], err[4200], img[4200], ref[4200], link[4200];
    struct stat st;
    int rc;
    at(log, sizeof log, "log.txt");
    at(err, sizeof err, "stderr.txt");
    at(img, sizeof img, "img.pfm");
    at(ref, sizeof ref, "ref.pfm");
    rc = run(log, err, ST_SHORT, "-o", img, "--stats", "/dev/stdout", scene, (char *)NULL);
    TEST_ASSERT(rc == 0 && has_text(log, "algo=hybrid\n"),
                "--stats /dev/stdout with stdout in a file: the stats are in the file (got %d)", rc);
    TEST_ASSERT(is_link_to("/dev/stdout", "/proc/self/fd/1"), "/dev/stdout is still the link");
    rc = run(log, err, ST_SHORT, "-o", img, "--stats", "/dev/stderr", scene, (char *)NULL);
    TEST_ASSERT(rc == 0 && has_text(err, "algo=hybrid\n"), "--stats /dev/stderr (got %d)", rc);
    TEST_ASSERT(is_link_to("/dev/stderr", "/proc/self/fd/2"), "/dev/stderr is still the link");
    rc = run(log, err, ST_SHORT, "-o", "pfm:/dev/stdout", "--aov", "s_a.pfm=caustic", "--variance",
             "s_v.ppm", scene, (char *)NULL);
    TEST_ASSERT(rc == 0 && same_bytes(log, ref), "-o pfm:/dev/stdout: the bytes of ref.pfm (got %d)",
                rc);
    rc = run(log, err, ST_SHORT, "-o", "pfm:/dev/null", "--stats", "/dev/fd/1", scene, (char *)NULL);
    TEST_ASSERT(rc == 0 && has_text(log, "algo=hybrid\n"), "--stats /dev/fd/1 (got %d)", rc);
    TEST_ASSERT(stat("/dev/null", &st) == 0 && S_ISCHR(st.st_mode),
                "... and -o pfm:/dev/null: written in place, still a device");
    rc = run(log, err, ST_SHORT, "-o", img, "--stats", "/dev/nosuch", scene, (char *)NULL);
    TEST_ASSERT(rc == 1 && has_text(err, "/dev/nosuch"), "a missing name under /dev is refused (got %d)",
                rc);
    at(link, sizeof link, "devlink"); /* a folder that resolves to /dev */
    remove(link);
    rc = symlink("/dev", link) == 0 ? run(log, err, ST_SHORT, "-o", img, "--stats",
                                          "devlink/nosuch", scene, (char *)NULL) : -3;
    TEST_ASSERT(rc == 1, "a missing name in a folder that resolves to /dev is refused (got %d)", rc);
    remove(link);
    rc = run(log, err, ST_SHORT, "-o", "pfm:/dev/stdout", "--stats", "-", scene, (char *)NULL);
    TEST_ASSERT(rc == 2 && has_text(err, "same file"), "/dev/stdout and '-' are one stream (got %d)",
                rc);
    TEST_ASSERT(entries("/dev", 0) == 4 && lstat("/dev/stdout", &st) == 0 && S_ISLNK(st.st_mode),
                "/dev holds its four names and nothing else (%d entries)", entries("/dev", 0));
}

/* Fork, enter the namespace, run the checks, hand the tally back. */
static void test_stream_dev(void)
{
    int fd[2], status = 0, p = 0, f = 0;
    pid_t pid;
    FILE *in;
    if (pipe(fd) != 0)
        return;
    fflush(stdout);
    pid = fork();
    if (pid == 0) {
        int s = ns_setup();
        close(fd[0]);
        test_passed_ = test_failed_ = 0;
        if (s == 0)
            ns_checks();
        else if (s < 0)
            test_failed_++;
        fflush(stdout);
        in = fdopen(fd[1], "w");
        if (in) {
            fprintf(in, "%d %d\n", test_passed_, test_failed_);
            fclose(in);
        }
        _exit(0);
    }
    close(fd[1]);
    in = fdopen(fd[0], "r");
    if (!in || fscanf(in, "%d %d", &p, &f) != 2)
        f = 1;
    if (in)
        fclose(in);
    waitpid(pid, &status, 0);
    test_passed_ += p;
    test_failed_ += f;
}
#else
static void test_stream_dev(void)
{
    printf("# skipped the /dev checks: they need Linux mount namespaces\n");
}
#endif

int main(void)
{
    const char *b = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    const char *t = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    char d[4200];
    mkdir(t, 0777);
    snprintf(d, sizeof d, "%s/stream", t);
    mkdir(d, 0777);
    if (!realpath(b, bin) || !realpath("scenes/cornell.scene", scene) || !realpath(d, dir)) {
        printf("FAIL: no binary at %s, no scenes/cornell.scene or no %s\n", b, d);
        return 1;
    }
    snprintf(d, sizeof d, "%s/-", dir); /* left by an mcpm that took "-" for a file name */
    remove(d);
    test_stream_images();
    test_stream_refused();
    test_stream_preview();
    test_stream_last();
    test_stream_dev();
    return TEST_REPORT("cli_stream");
}
