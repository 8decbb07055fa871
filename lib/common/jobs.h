/*
 * jobs.h - run n independent jobs at once, one per thread (the calling thread takes job 0),
 * and wait for all.  The block coders use it for SISR_P_THREADS / sisr_dctx_set_threads:
 * each job owns its inputs and outputs, and the caller combines them in block order, so the
 * bytes do not depend on the thread count.  A thread that cannot be started runs its job on
 * the calling thread instead.
 */
#ifndef SISR_JOBS_H
#define SISR_JOBS_H

typedef void (*job_fn)(void *arg, int j);

/* n <= 0: nothing runs. */
void sisri_jobs_run(int n, job_fn fn, void *arg);

#endif
