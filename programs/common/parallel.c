/*
 * parallel.c - the ordered parallel map of -T (see parallel.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "parallel.h"

#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

typedef struct {
    size_t n, window, next, taken;
    void **result;
    unsigned char *done;
    int stop;
    par_work_fn work;
    void *ctx;
    pthread_mutex_t mu;
    pthread_cond_t cv;
} par_state;

static void *worker(void *arg)
{
    par_state *s = arg;
    pthread_mutex_lock(&s->mu);
    for (;;) {
        while (!s->stop && s->next < s->n && s->next >= s->taken + s->window)
            pthread_cond_wait(&s->cv, &s->mu);
        if (s->stop || s->next >= s->n) break;
        size_t i = s->next++;
        pthread_mutex_unlock(&s->mu);
        void *r = s->work(s->ctx, i);
        pthread_mutex_lock(&s->mu);
        s->result[i] = r;
        s->done[i] = 1;
        pthread_cond_broadcast(&s->cv);
    }
    pthread_mutex_unlock(&s->mu);
    return NULL;
}

int par_run(size_t n, int threads, size_t window, par_work_fn work, par_take_fn take, void *ctx)
{
    if (threads <= 1 || n <= 1) {
        int stopping = 0;
        for (size_t i = 0; i < n && !stopping; i++)
            stopping = take(ctx, i, work(ctx, i), 0);
        return 0;
    }
    par_state s = {0};
    s.n = n;
    s.window = window < (size_t)threads ? (size_t)threads : window;
    s.work = work;
    s.ctx = ctx;
    s.result = calloc(n, sizeof *s.result);
    s.done = calloc(n, 1);
    pthread_t *tid = calloc((size_t)threads, sizeof *tid);
    if (!s.result || !s.done || !tid) {
        free(s.result);
        free(s.done);
        free(tid);
        return -1;
    }
    pthread_mutex_init(&s.mu, NULL);
    pthread_cond_init(&s.cv, NULL);
    int started = 0;
    for (int t = 0; t < threads && (size_t)t < n; t++)
        if (pthread_create(&tid[t], NULL, worker, &s) == 0) started++;
        else break;
    if (started == 0) {
        pthread_mutex_destroy(&s.mu);
        pthread_cond_destroy(&s.cv);
        free(s.result);
        free(s.done);
        free(tid);
        return -1;
    }
    int stopping = 0;
    for (size_t i = 0; i < n; i++) {
        pthread_mutex_lock(&s.mu);
        if (stopping && i >= s.next) { /* never claimed: nothing to free */
            pthread_mutex_unlock(&s.mu);
            break;
        }
        while (!s.done[i]) pthread_cond_wait(&s.cv, &s.mu);
        void *r = s.result[i];
        pthread_mutex_unlock(&s.mu);
        int st = take(ctx, i, r, stopping);
        pthread_mutex_lock(&s.mu);
        s.taken = i + 1;
        if (st && !stopping) {
            stopping = 1;
            s.stop = 1;
        }
        pthread_cond_broadcast(&s.cv);
        pthread_mutex_unlock(&s.mu);
    }
    for (int t = 0; t < started; t++) pthread_join(tid[t], NULL);
    pthread_mutex_destroy(&s.mu);
    pthread_cond_destroy(&s.cv);
    free(s.result);
    free(s.done);
    free(tid);
    return 0;
}

int par_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 256 ? 256 : (int)n;
}
