/* test_io.c -- the guarded file system of src/io.c: reads refuse devices,
 * FIFOs, directories and over-limit files without reading them; outputs
 * never touch a name the caller did not give (planted symlinks, devices,
 * FIFOs, directories, over-long names), and abort removes only the
 * temporary.  Scratch files live in $MCPM_TMP/io.  A FIFO that blocked
 * would hang the suite, so an alarm ends the binary (no tally = failure). */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "io.h"
#include "test.h"

static char dir[1024];

static void at(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", dir, name);
}

static void put(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* The whole (small) file as a string in buf; "" when unreadable. */
static const char *get(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "rb");
    size_t k = 0;
    buf[0] = '\0';
    if (f) {
        k = fread(buf, 1, n - 1, f);
        fclose(f);
    }
    buf[k] = '\0';
    return buf;
}

static int kind_is(const char *path, mode_t kind)
{
    struct stat st;
    return lstat(path, &st) == 0 && (st.st_mode & S_IFMT) == kind;
}

/* Number of mcpm temporaries (".*.mcpm-*.tmp") left in dir. */
static int temps_left(void)
{
    DIR *d = opendir(dir);
    struct dirent *de;
    int n = 0;
    if (!d)
        return -1;
    while ((de = readdir(d)) != NULL)
        n += strstr(de->d_name, ".mcpm-") != NULL;
    closedir(d);
    return n;
}

static void test_read(void)
{
    char p[1200], *data = NULL;
    size_t len = 0;
    struct err e;
    int fd;
    at(p, sizeof p, "small.txt");
    put(p, "hello\n");
    TEST_ASSERT(io_read_file(p, 100, &data, &len, &e) == 0 && len == 6 &&
                    strcmp(data, "hello\n") == 0,
                "regular file read whole, NUL-terminated");
    free(data);
    TEST_ASSERT(io_read_file(p, 5, &data, &len, &e) != 0 && strstr(e.msg, "too large") &&
                    strstr(e.msg, "6 bytes"),
                "one byte over the limit is refused with the size (%s)", e.msg);
    TEST_ASSERT(io_read_file(p, 6, &data, &len, &e) == 0 && len == 6, "exactly the limit is fine");
    free(data);
    /* 1 GiB + 1, sparse: refused from its size, so this costs nothing. */
    at(p, sizeof p, "big.obj");
    fd = open(p, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    TEST_ASSERT(fd >= 0 && ftruncate(fd, (off_t)IO_READ_MAX + 1) == 0, "sparse file made");
    if (fd >= 0)
        close(fd);
    TEST_ASSERT(io_read_file(p, IO_READ_MAX, &data, &len, &e) != 0 &&
                    strstr(e.msg, "1073741825 bytes") && strstr(e.msg, p),
                "over-limit file refused from stat (%s)", e.msg);
    remove(p);
    TEST_ASSERT(io_read_file("/dev/zero", IO_READ_MAX, &data, &len, &e) != 0 &&
                    strstr(e.msg, "'/dev/zero'") && strstr(e.msg, "character device"),
                "/dev/zero refused (%s)", e.msg);
    TEST_ASSERT(io_read_file(dir, IO_READ_MAX, &data, &len, &e) != 0 && strstr(e.msg, "directory"),
                "a directory is refused (%s)", e.msg);
    at(p, sizeof p, "fifo");
    remove(p);
    TEST_ASSERT(mkfifo(p, 0644) == 0, "mkfifo");
    TEST_ASSERT(io_read_file(p, IO_READ_MAX, &data, &len, &e) != 0 && strstr(e.msg, "FIFO"),
                "a FIFO is refused without blocking (%s)", e.msg);
    remove(p);
    at(p, sizeof p, "missing");
    TEST_ASSERT(io_read_file(p, 100, &data, &len, &e) != 0 && strstr(e.msg, "cannot open"),
                "missing file: cannot open (%s)", e.msg);
    /* A regular file whose stat size (0) lies: the bound holds while reading. */
    if (access("/proc/self/status", R_OK) == 0)
        TEST_ASSERT(io_read_file("/proc/self/status", 16, &data, &len, &e) != 0 &&
                        strstr(e.msg, "too large"),
                    "a file growing past its stat size is cut at the limit (%s)", e.msg);
}

/* Write text to path through io_out; returns 0 when committed. */
static int write_out(const char *path, const char *text, struct err *e)
{
    struct io_out o;
    if (io_out_open(&o, path, e))
        return -1;
    fputs(text, o.f);
    if (io_out_close(&o, e) || io_out_commit(&o, e))
        return -1;
    return 0;
}

static void test_out_basic(void)
{
    char p[1200], q[1200], buf[256];
    struct io_out o;
    struct err e;
    at(p, sizeof p, "out.txt");
    remove(p);
    TEST_ASSERT(write_out(p, "one\n", &e) == 0 && strcmp(get(p, buf, sizeof buf), "one\n") == 0,
                "output written and renamed (%s)", e.msg);
    TEST_ASSERT(temps_left() == 0, "no temporary left after commit");
    /* abort: the target keeps its old bytes, the temporary is gone */
    TEST_ASSERT(io_out_open(&o, p, &e) == 0, "open again");
    fputs("two\n", o.f);
    io_out_abort(&o);
    io_out_abort(&o);
    TEST_ASSERT(strcmp(get(p, buf, sizeof buf), "one\n") == 0, "abort leaves the target alone");
    TEST_ASSERT(temps_left() == 0, "abort removes the temporary");
    /* closed but not committed, then aborted: still nothing changes */
    TEST_ASSERT(io_out_open(&o, p, &e) == 0 && io_out_close(&o, &e) == 0, "open+close");
    io_out_abort(&o);
    TEST_ASSERT(strcmp(get(p, buf, sizeof buf), "one\n") == 0 && temps_left() == 0,
                "close then abort changes nothing");
    /* a symlink named by the user is replaced; its target is left alone */
    at(q, sizeof q, "link_target.txt");
    put(q, "target\n");
    at(p, sizeof p, "link.txt");
    remove(p);
    TEST_ASSERT(symlink(q, p) == 0, "symlink");
    TEST_ASSERT(write_out(p, "new\n", &e) == 0 && kind_is(p, S_IFREG) &&
                    strcmp(get(p, buf, sizeof buf), "new\n") == 0 &&
                    strcmp(get(q, buf, sizeof buf), "target\n") == 0,
                "output onto a symlink replaces the link, not its target");
}

/* Planted names: "out.pfm.tmp" (the old fixed temporary) and the first
 * name io would pick both point at a victim; neither may be followed. */
static void test_out_planted(void)
{
    char p[1200], victim[1200], plant[1300], buf[256];
    struct err e;
    at(victim, sizeof victim, "victim.txt");
    put(victim, "precious\n");
    at(p, sizeof p, "out.pfm");
    remove(p);
    snprintf(plant, sizeof plant, "%s.tmp", p);
    remove(plant);
    TEST_ASSERT(symlink(victim, plant) == 0, "planted out.pfm.tmp");
    snprintf(plant, sizeof plant, "%s/.out.pfm.mcpm-%ld-0.tmp", dir, (long)getpid());
    remove(plant);
    TEST_ASSERT(symlink(victim, plant) == 0, "planted first temporary name");
    TEST_ASSERT(write_out(p, "image\n", &e) == 0, "write beside planted links (%s)", e.msg);
    TEST_ASSERT(strcmp(get(victim, buf, sizeof buf), "precious\n") == 0, "victim untouched");
    TEST_ASSERT(strcmp(get(p, buf, sizeof buf), "image\n") == 0, "output written");
    TEST_ASSERT(kind_is(plant, S_IFLNK), "planted link itself left alone");
    remove(plant);
    snprintf(plant, sizeof plant, "%s.tmp", p);
    remove(plant);
}

static void test_out_refused(void)
{
    char p[1200], buf[1300];
    struct io_out o;
    struct err e;
    at(p, sizeof p, "fifo_out");
    remove(p);
    TEST_ASSERT(mkfifo(p, 0644) == 0, "mkfifo");
    TEST_ASSERT(io_out_open(&o, p, &e) != 0 && strstr(e.msg, "FIFO") && kind_is(p, S_IFIFO),
                "FIFO output refused, FIFO still there (%s)", e.msg);
    remove(p);
    /* a device, reached through a symlink in the scratch folder, so even a
     * regression replaces only the link, never the real /dev/null */
    at(p, sizeof p, "null_link");
    remove(p);
    TEST_ASSERT(symlink("/dev/null", p) == 0, "symlink to /dev/null");
    TEST_ASSERT(io_out_open(&o, p, &e) != 0 && strstr(e.msg, "device") && kind_is(p, S_IFLNK) &&
                    kind_is("/dev/null", S_IFCHR),
                "device output refused (%s)", e.msg);
    remove(p);
    TEST_ASSERT(io_out_open(&o, dir, &e) != 0 && strstr(e.msg, "directory") && kind_is(dir, S_IFDIR),
                "directory output refused (%s)", e.msg);
    snprintf(buf, sizeof buf, "%s/", dir);
    at(p, sizeof p, "plain");
    put(p, "x");
    snprintf(buf, sizeof buf, "%s/x.pfm", p);
    TEST_ASSERT(io_check_writable(buf, &e) != 0, "a path under a regular file is unwritable");
    at(p, sizeof p, "no/such/x.pfm");
    TEST_ASSERT(io_check_writable(p, &e) != 0 && strstr(e.msg, "No such"),
                "a path in a missing folder is unwritable (%s)", e.msg);
    at(p, sizeof p, "ok.pfm");
    remove(p);
    TEST_ASSERT(io_check_writable(p, &e) == 0 && access(p, F_OK) != 0 && temps_left() == 0,
                "a writable path passes the check and nothing is left (%s)", e.msg);
    TEST_ASSERT(io_out_open(&o, "", &e) != 0, "empty path refused");
    io_out_abort(&o);
}

/* A path whose last component is too long for the OS, next to a file whose
 * name is its prefix: the old fixed 520-byte buffer truncated one into the
 * other; now the long name is an error and the other file is untouched. */
static void test_out_long(void)
{
    char name[400], p[1600], victim[1600], buf[256];
    struct err e;
    memset(name, 'a', 300);
    name[300] = '\0';
    snprintf(p, sizeof p, "%s/%s.txt", dir, name);
    name[250] = '\0';
    snprintf(victim, sizeof victim, "%s/%s", dir, name);
    put(victim, "keep\n");
    TEST_ASSERT(write_out(p, "x\n", &e) != 0 && strstr(e.msg, "too long"),
                "over-long name refused (%s)", e.msg);
    TEST_ASSERT(strcmp(get(victim, buf, sizeof buf), "keep\n") == 0, "prefix-named file untouched");
    TEST_ASSERT(temps_left() == 0, "nothing left behind");
    remove(victim);
    /* a long (but legal) name still gets its temporary in the same folder */
    name[250] = '\0';
    snprintf(p, sizeof p, "%s/%s.pfm", dir, name);
    TEST_ASSERT(write_out(p, "y\n", &e) == 0 && strcmp(get(p, buf, sizeof buf), "y\n") == 0,
                "254-character name written (%s)", e.msg);
    remove(p);
}

static void test_same_file(void)
{
    char a[1200], b[1200], c[1200];
    at(a, sizeof a, "same.pfm");
    snprintf(b, sizeof b, "%s/./same.pfm", dir);
    remove(a);
    TEST_ASSERT(io_same_file(a, b), "x and ./x before either exists");
    TEST_ASSERT(io_same_file(a, a), "identical strings");
    at(c, sizeof c, "other.pfm");
    TEST_ASSERT(!io_same_file(a, c), "different names differ");
    put(a, "x");
    TEST_ASSERT(io_same_file(a, b), "x and ./x once it exists");
    remove(c);
    TEST_ASSERT(link(a, c) == 0 && io_same_file(a, c), "a hard link is the same file");
    remove(c);
    TEST_ASSERT(symlink(a, c) == 0 && io_same_file(a, c), "a symlink is the same file");
    remove(c);
    remove(a);
    TEST_ASSERT(!io_same_file("same.pfm", "sub/same.pfm"), "same name, other folder");
}

int main(void)
{
    const char *tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    mkdir(tmp, 0777);
    /* absolute, so the symlinks planted below resolve from any folder */
    snprintf(dir, sizeof dir, "%s/io", tmp);
    mkdir(dir, 0777);
    if (dir[0] != '/') {
        char cwd[512];
        if (!getcwd(cwd, sizeof cwd))
            return 1;
        snprintf(dir, sizeof dir, "%s/%s/io", cwd, tmp);
    }
    alarm(60); /* a blocking open would otherwise hang the suite */
    test_read();
    test_out_basic();
    test_out_planted();
    test_out_refused();
    test_out_long();
    test_same_file();
    return TEST_REPORT("io");
}
