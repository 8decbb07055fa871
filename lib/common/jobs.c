/* jobs.c - see jobs.h. */
#include "jobs.h"

#include <pthread.h>

#define JOBS_MAX 256

typedef struct {
    job_fn fn;
    void *arg;
    int j;
} job;

static void *run_one(void *p)
{
    job *jb = p;
    jb->fn(jb->arg, jb->j);
    return NULL;
}

void sisri_jobs_run(int n, job_fn fn, void *arg)
{
    if (n <= 0) return;
    if (n > JOBS_MAX) n = JOBS_MAX;
    pthread_t tid[JOBS_MAX];
    job jb[JOBS_MAX];
    int started[JOBS_MAX];
    for (int j = 1; j < n; j++) {
        jb[j] = (job){fn, arg, j};
        started[j] = pthread_create(&tid[j], NULL, run_one, &jb[j]) == 0;
    }
    fn(arg, 0);
    for (int j = 1; j < n; j++) {
        if (started[j]) pthread_join(tid[j], NULL);
        else fn(arg, j);
    }
}
