/*
 * parallel.h - an ordered parallel map for -T: items 0..n-1 are worked on by `threads`
 * threads, and their results handed to `take` on the calling thread in item order, so the
 * output is the same bytes whatever the thread count.  At most `window` items are ahead of
 * the one being taken (memory stays bounded).  With threads <= 1 nothing is spawned.
 */
#ifndef SISRZ_PARALLEL_H
#define SISRZ_PARALLEL_H

#include <stddef.h>

/* Runs in a worker thread; returns the item's result (may be NULL). */
typedef void *(*par_work_fn)(void *ctx, size_t i);
/* Runs on the calling thread, in order.  Returns nonzero to stop: the items not yet taken are
 * then handed over with stopping = 1, only to be freed. */
typedef int (*par_take_fn)(void *ctx, size_t i, void *result, int stopping);

/* 0, or -1 if threads could not be started (then nothing ran). */
int par_run(size_t n, int threads, size_t window, par_work_fn work, par_take_fn take, void *ctx);

/* -T 0: the number of cores online (at least 1). */
int par_cores(void);

#endif
