/*
 * progress.c - progress indicator (see progress.h).  The CLI handles one file at a time, so
 * the state is static.
 */
#define _POSIX_C_SOURCE 200809L
#include "progress.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define PROGRESS_MIN_SIZE (4u << 20) /* bytes: a bigger input shows progress at once */
#define PROGRESS_DELAY 0.5           /* seconds: a slower operation shows progress */
#define PROGRESS_PERIOD 0.1          /* seconds between redraws */

static int enabled;
static const char *cur_name;
static uint64_t cur_total, cur_done;
static double t_start, t_last;
static int last_len;                /* characters drawn on the line, 0 = nothing drawn */
static volatile sig_atomic_t drawn; /* read by the signal handler */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

void progress_enable(int on) { enabled = on; }

void progress_start(const char *name, uint64_t total)
{
    cur_name = name;
    cur_total = total;
    cur_done = 0;
    t_start = now();
    t_last = 0;
}

uint64_t progress_done(void) { return cur_done; }

int progress_callback(void *opaque, uint64_t done, uint64_t total)
{
    char line[512];
    double t;
    int n;

    (void)opaque;
    cur_done = done;
    if (!enabled || !cur_name)
        return 0;
    if (total == 0)
        total = cur_total;
    t = now();
    if (total < PROGRESS_MIN_SIZE && t - t_start < PROGRESS_DELAY)
        return 0;
    if (last_len > 0 && t - t_last < PROGRESS_PERIOD)
        return 0;
    t_last = t;
    if (total > 0) {
        unsigned pct = (unsigned)(done >= total ? 100 : done * 100 / total);
        n = snprintf(line, sizeof line, "%s: %3u%%", cur_name, pct);
    } else {
        n = snprintf(line, sizeof line, "%s: %.1f MB", cur_name, (double)done / 1e6);
    }
    if (n < 0)
        return 0;
    if (n >= (int)sizeof line)
        n = (int)sizeof line - 1;
    /* pad with spaces over a longer previous line */
    fprintf(stderr, "\r%s%*s", line, last_len > n ? last_len - n : 0, "");
    fflush(stderr);
    if (n > last_len)
        last_len = n;
    drawn = 1;
    return 0;
}

void progress_clear(void)
{
    if (last_len > 0) {
        fprintf(stderr, "\r%*s\r", last_len, "");
        fflush(stderr);
        last_len = 0;
        drawn = 0;
    }
}

void progress_end(void)
{
    progress_clear();
    cur_name = NULL;
}

void progress_signal_cleanup(void)
{
    if (drawn)
        (void)!write(STDERR_FILENO, "\n", 1);
}
