/*
 * pthread.h - one thread, for wasm32-wasi builds (make web).  Debian's wasi-libc has no
 * threads, and the decoder needs only what one thread does: locks that are never contended,
 * a once, and thread creation that fails, so that lib/common/jobs.c runs every job itself.
 * Only the web build puts this folder on the include path.
 */
#ifndef SISR_WEB_PTHREAD_H
#define SISR_WEB_PTHREAD_H

#include <errno.h>
#include <sys/types.h> /* wasi-libc (musl) defines the pthread types there */

#define PTHREAD_MUTEX_INITIALIZER {{{0}}}
#define PTHREAD_ONCE_INIT 0

static inline int pthread_mutex_init(pthread_mutex_t *m, const pthread_mutexattr_t *a)
{
    (void)a;
    (void)m;
    return 0;
}
static inline int pthread_mutex_destroy(pthread_mutex_t *m) { (void)m; return 0; }
static inline int pthread_mutex_lock(pthread_mutex_t *m) { (void)m; return 0; }
static inline int pthread_mutex_unlock(pthread_mutex_t *m) { (void)m; return 0; }
static inline int pthread_once(pthread_once_t *o, void (*fn)(void))
{
    if (!*o) {
        *o = 1;
        fn();
    }
    return 0;
}
static inline int pthread_create(pthread_t *t, const pthread_attr_t *a, void *(*fn)(void *), void *arg)
{
    (void)t, (void)a, (void)fn, (void)arg;
    return EAGAIN; /* no threads: the caller runs the job itself */
}
static inline int pthread_join(pthread_t t, void **ret)
{
    (void)t, (void)ret;
    return EINVAL;
}

#endif
