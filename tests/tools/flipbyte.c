/*
 * flipbyte.c - damage a .sisr file and check that the decoder rejects it (helper of
 * tests/cli/test_corrupt.sh, which compiles it with cc; it does not use libsisr).
 *
 *   flipbyte FILE POS [XOR]            write FILE with byte POS xor XOR (default 0x55) to stdout
 *   flipbyte sweep MODE FILE DIR UNSISRZ [DENSE STEP TOFILE_EVERY JOBS]
 *
 * sweep damages FILE at every position (MODE flip: byte p xor 0x55; MODE trunc: the first p
 * bytes, p = 0..size-1), every position below DENSE (default: all) and then every STEPth
 * (default 7), and for each runs
 *   UNSISRZ -c DIR/sN/damaged.sisr > DIR/outN      (and, for every TOFILE_EVERYth position,
 *   UNSISRZ DIR/tN/damaged.sisr)                    also the to-a-file form, in its own dir)
 * under a 10-second alarm (a hang shows up as SIGALRM), JOBS at a time (default 2).
 * Every run must exit with status 1 (not 0, not a signal) and say why on stderr: flip runs
 * "corrupt", "truncated", "unsupported" or "not in .sisr format"; trunc runs "truncated",
 * "not in .sisr format" or "corrupt" (case-insensitive).  The to-a-file form must leave
 * nothing in its directory but damaged.sisr.
 *
 * Prints "tried N tofile M bad K" and then one line "pos=P form: what" per bad run.
 * Exit status 0 on a completed sweep (whatever it found), 2 on a usage or setup error.
 */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#define MAX_JOBS 8
#define TIMEOUT_S 10

static unsigned char *data;
static size_t size;
static int mode_trunc;
static const char *dir, *unsisrz;

static void die(const char *what)
{
    fprintf(stderr, "flipbyte: %s: %s\n", what, strerror(errno));
    exit(2);
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) die(path);
    size_t cap = 4096, len = 0;
    unsigned char *p = malloc(cap);
    if (!p) die("malloc");
    for (;;) {
        if (len == cap) {
            cap *= 2;
            p = realloc(p, cap);
            if (!p) die("realloc");
        }
        size_t got = fread(p + len, 1, cap - len, f);
        if (got == 0) break;
        len += got;
    }
    if (ferror(f)) die(path);
    fclose(f);
    *n = len;
    return p;
}

static void write_file(const char *path, const unsigned char *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) die(path);
    if (n && fwrite(p, 1, n, f) != n) die(path);
    if (fclose(f) != 0) die(path);
}

/* case-insensitive substring */
static int has(const char *hay, const char *needle)
{
    size_t nl = strlen(needle);
    for (; *hay; hay++) {
        size_t i = 0;
        while (i < nl && hay[i] && tolower((unsigned char)hay[i]) == tolower((unsigned char)needle[i]))
            i++;
        if (i == nl) return 1;
    }
    return 0;
}

typedef struct {
    pid_t pid;
    size_t pos;
    int tofile, retries;
    char slot[4096], err[4096];
} job;

static job jobs[MAX_JOBS];
static size_t nbad;
static char **bad; /* lines, reported at the end */

static void report(size_t pos, int tofile, const char *what, const char *detail)
{
    char line[1200];
    snprintf(line, sizeof line, "pos=%zu %s: %s%s", pos, tofile ? "unsisrz FILE" : "unsisrz -c",
             what, detail);
    bad = realloc(bad, (nbad + 1) * sizeof *bad);
    if (!bad) die("realloc");
    bad[nbad++] = strdup(line);
}

/* Writes the damaged file for position pos into path. */
static void damage(const char *path, size_t pos)
{
    if (mode_trunc) {
        write_file(path, data, pos);
        return;
    }
    data[pos] ^= 0x55;
    write_file(path, data, size);
    data[pos] ^= 0x55;
}

static void start(job *j, size_t pos, int tofile, int slotno)
{
    char damaged[4200], out[4200];
    snprintf(j->slot, sizeof j->slot, "%s/%c%d", dir, tofile ? 't' : 's', slotno);
    snprintf(j->err, sizeof j->err, "%s/err%c%d", dir, tofile ? 't' : 's', slotno);
    mkdir(j->slot, 0700);
    snprintf(damaged, sizeof damaged, "%s/damaged.sisr", j->slot);
    snprintf(out, sizeof out, "%s/out%c%d", dir, tofile ? 't' : 's', slotno);
    damage(damaged, pos);
    if (j->pos != pos || j->tofile != tofile) j->retries = 0;
    j->pos = pos;
    j->tofile = tofile;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) die("fork");
    if (pid == 0) {
        int in = open("/dev/null", O_RDONLY);
        int o = open(tofile ? "/dev/null" : out, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        int e = open(j->err, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        if (in < 0 || o < 0 || e < 0) _exit(125);
        dup2(in, 0);
        dup2(o, 1);
        dup2(e, 2);
        signal(SIGALRM, SIG_DFL);
        alarm(TIMEOUT_S);
        if (tofile) execl(unsisrz, unsisrz, damaged, (char *)NULL);
        else execl(unsisrz, unsisrz, "-c", damaged, (char *)NULL);
        fprintf(stderr, "flipbyte: cannot run %s: %s\n", unsisrz, strerror(errno));
        _exit(126);
    }
    j->pid = pid;
}

/* Returns 1 if the run could not start (the program is being rebuilt?): run it again. */
static int finish(job *j, int status)
{
    char msg[600] = "";
    FILE *f = fopen(j->err, "rb");
    if (f) {
        size_t n = fread(msg, 1, sizeof msg - 1, f);
        msg[n] = 0;
        fclose(f);
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 126 && has(msg, "flipbyte: cannot run") &&
        j->retries < 5) {
        j->retries++;
        j->pid = 0;
        return 1;
    }
    for (char *c = msg; *c; c++)
        if (*c == '\n') *c = '|';
    char st[64];
    if (WIFSIGNALED(status)) {
        int s = WTERMSIG(status);
        snprintf(st, sizeof st, "%s (signal %d); stderr: ", s == SIGALRM ? "hung: killed after 10 s" : "crashed", s);
        report(j->pos, j->tofile, st, msg);
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 1) {
        snprintf(st, sizeof st, "exit status %d (want 1); stderr: ", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
        report(j->pos, j->tofile, st, msg);
    } else {
        int ok = has(msg, "truncated") || has(msg, "not in .sisr format") || has(msg, "corrupt") ||
                 (!mode_trunc && has(msg, "unsupported"));
        if (!ok)
            report(j->pos, j->tofile, "exit 1 but stderr does not say corrupt/truncated/"
                   "unsupported/not in .sisr format: ", msg);
    }
    if (j->tofile) {
        DIR *d = opendir(j->slot);
        if (!d) die(j->slot);
        struct dirent *de;
        while ((de = readdir(d)) != NULL) {
            const char *n = de->d_name;
            if (!strcmp(n, ".") || !strcmp(n, "..") || !strcmp(n, "damaged.sisr")) continue;
            report(j->pos, 1, "left a file behind: ", n);
            char p[8300];
            snprintf(p, sizeof p, "%s/%s", j->slot, n);
            unlink(p);
        }
        closedir(d);
    }
    j->pid = 0;
    return 0;
}

static int sweep(int argc, char **argv)
{
    if (argc < 6) return -1;
    if (!strcmp(argv[2], "trunc")) mode_trunc = 1;
    else if (strcmp(argv[2], "flip")) return -1;
    data = slurp(argv[3], &size);
    dir = argv[4];
    unsisrz = argv[5];
    size_t dense = argc > 6 ? strtoull(argv[6], NULL, 10) : (size_t)-1;
    size_t step = argc > 7 ? strtoull(argv[7], NULL, 10) : 7;
    size_t tofile_every = argc > 8 ? strtoull(argv[8], NULL, 10) : 1;
    int njobs = argc > 9 ? atoi(argv[9]) : 2;
    if (step < 1) step = 1;
    if (njobs < 1) njobs = 1;
    if (njobs > MAX_JOBS) njobs = MAX_JOBS;

    /* the work list: (position, form) pairs */
    size_t nwork = 0, cap = 2 * size + 2, tried = 0, tofile = 0;
    size_t *wpos = malloc(cap * sizeof *wpos);
    int *wtf = malloc(cap * sizeof *wtf);
    if (!wpos || !wtf) die("malloc");
    size_t k = 0;
    for (size_t p = 0; p < size; p++) {
        if (p >= dense && (p - dense) % step != 0) continue;
        wpos[nwork] = p;
        wtf[nwork++] = 0;
        tried++;
        if (tofile_every && k % tofile_every == 0) {
            wpos[nwork] = p;
            wtf[nwork++] = 1;
            tofile++;
        }
        k++;
    }

    size_t next = 0;
    int running = 0;
    while (next < nwork || running) {
        while (running < njobs && next < nwork) {
            int s = 0;
            while (jobs[s].pid) s++;
            start(&jobs[s], wpos[next], wtf[next], s);
            next++;
            running++;
        }
        int status;
        pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0) {
            if (errno == EINTR) continue;
            die("waitpid");
        }
        for (int s = 0; s < njobs; s++)
            if (jobs[s].pid == pid) {
                running--;
                if (finish(&jobs[s], status)) { /* could not start: again, after a pause */
                    sleep(1);
                    start(&jobs[s], jobs[s].pos, jobs[s].tofile, s);
                    running++;
                }
                break;
            }
    }
    printf("tried %zu tofile %zu bad %zu\n", tried, tofile, nbad);
    for (size_t i = 0; i < nbad; i++) printf("%s\n", bad[i]);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "sweep")) {
        int rc = sweep(argc, argv);
        if (rc == 0) return 0;
    } else if (argc == 3 || argc == 4) {
        size_t n;
        unsigned char *p = slurp(argv[1], &n);
        size_t pos = strtoull(argv[2], NULL, 10);
        unsigned x = argc == 4 ? (unsigned)strtoul(argv[3], NULL, 0) : 0x55;
        if (pos < n) p[pos] ^= (unsigned char)x;
        if (n && fwrite(p, 1, n, stdout) != n) die("stdout");
        return fflush(stdout) == 0 ? 0 : 2;
    }
    fprintf(stderr, "usage: flipbyte FILE POS [XOR] > damaged\n"
                    "       flipbyte sweep flip|trunc FILE DIR UNSISRZ [DENSE STEP TOFILE_EVERY JOBS]\n");
    return 2;
}
