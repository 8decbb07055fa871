/*
 * progress.h - the "clip.bvh: 45%" line on stderr.
 *
 * Shown only when enabled (stderr is a terminal and not -q), and only for work that is worth
 * it: the input is over 4 MB, or the operation has already taken half a second.  One line,
 * redrawn with \r, erased at the end so that the terminal is left as it was.
 */
#ifndef SISRZ_PROGRESS_H
#define SISRZ_PROGRESS_H

#include <stdint.h>

void progress_enable(int on);
/* Start a new operation on NAME; total = input size in bytes, 0 if unknown. */
void progress_start(const char *name, uint64_t total);
/* The sisr_progress_fn given to the library (opaque unused).  Never asks to stop. */
int progress_callback(void *opaque, uint64_t done, uint64_t total);
/* Bytes of input the library reported as consumed during the current operation. */
uint64_t progress_done(void);
/* Erase the line if it is drawn (before a message, and at the end of an operation). */
void progress_clear(void);
void progress_end(void);
/* Async-signal-safe: end the line with a newline if it is drawn. */
void progress_signal_cleanup(void);

#endif
