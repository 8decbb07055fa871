/*
 * check.h - header-only test helper of the test programs of tests/lib and tests/programs (one translation unit per test).
 *
 *   CHECK(cond, "name")            prints "PASS name" or "FAIL name (file:line)"
 *   CHECKF(cond, "fmt %d", ...)    the same with a printf-style name
 *   SKIP("name", "why")            prints "SKIP name: why"
 *   return check_done();           at the end of main(): 0 if nothing failed, 1 otherwise
 *
 * CHECK and CHECKF evaluate to the truth value of cond, so a test can stop early:
 *   if (!CHECK(p != NULL, "alloc")) return check_done();
 * stdout is flushed after every line so that a crash loses nothing already reported.
 * tests/run.sh counts the PASS/FAIL/SKIP lines.
 */
#ifndef SISR_TEST_CHECK_H
#define SISR_TEST_CHECK_H

#include <stdarg.h>
#include <stdio.h>

static int check_passed_;
static int check_failed_;
static int check_skipped_;

#if defined(__GNUC__) || defined(__clang__)
#define CHECK_PRINTF_(f, a) __attribute__((format(printf, f, a)))
#else
#define CHECK_PRINTF_(f, a)
#endif

static inline int check_report_(int ok, const char *file, int line, const char *fmt, ...)
    CHECK_PRINTF_(4, 5);

static inline int check_report_(int ok, const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    fputs(ok ? "PASS " : "FAIL ", stdout);
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    if (ok) {
        check_passed_++;
        fputc('\n', stdout);
    } else {
        check_failed_++;
        printf(" (%s:%d)\n", file, line);
    }
    fflush(stdout);
    return ok;
}

static inline void check_skip_(const char *name, const char *why)
{
    check_skipped_++;
    printf("SKIP %s: %s\n", name, why);
    fflush(stdout);
}

static inline int check_done(void)
{
    fflush(stdout);
    return check_failed_ > 0 ? 1 : 0;
}

#define CHECK(cond, name) check_report_(!!(cond), __FILE__, __LINE__, "%s", (name))
#define CHECKF(cond, ...) check_report_(!!(cond), __FILE__, __LINE__, __VA_ARGS__)
#define SKIP(name, why) check_skip_((name), (why))

#endif /* SISR_TEST_CHECK_H */
