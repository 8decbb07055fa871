/* fuzz_archive.c - the archive reader on arbitrary bytes, as a player uses it: open, list
 * every entry, then for each clip its info, a whole decode, a few frame ranges as text and as
 * floats, and a sisr_player sampled at frame times and between them in every layout, under a
 * 64 MiB memory limit.  (A plain file opens as an archive of one clip.)
 * `make fuzz` links crc_repair.c: its mutator keeps the CRCs right. */
#include "fuzz.h"

#include <stdlib.h>

#include "sisr.h"

/* A clip whose entry promises more than this is only listed: a few bytes can claim a clip
 * of millions of frames, and decoding it would only make the fuzzer slow.  (The library's
 * own bound, sisr_dctx_set_max_output, is set too; the floats of decode_frames are ours.) */
#define MAX_OUTPUT (64u << 20)
#define MAX_VALUES (4u << 20)

static void clip(sisr_archive *a, size_t i, FILE *out)
{
    static const uint64_t ranges[][2] = {{0, 1}, {3, 20}, {15, 2}, {0, 0}};
    sisr_clip_entry e;
    sisr_info info;
    sisr_archive_entry(a, i, &e);
    (void)sisr_archive_find(a, e.name);
    (void)sisr_archive_info(a, i, &info);
    if (e.output_size > MAX_OUTPUT || e.channels == 0 || e.frames > MAX_VALUES / e.channels) return;
    (void)sisr_archive_decode(a, i, out);
    for (size_t r = 0; r < sizeof ranges / sizeof *ranges; r++) {
        uint64_t first = ranges[r][0], count = ranges[r][1];
        (void)sisr_archive_decode_range(a, i, first, count, out);
        /* decode_frames wants a range inside the clip (count 0 would mean to the end) */
        if (first >= e.frames) continue;
        if (count == 0 || count > e.frames - first) count = e.frames - first;
        float *v = malloc(sizeof(float) * (size_t)count * e.channels);
        if (v) (void)sisr_archive_decode_frames(a, i, first, count, v);
        free(v);
    }
    sisr_player *p = NULL;
    if (sisr_player_open(&p, a, i) != SISR_OK) return;
    size_t n = 0;
    for (int l = SISR_LAYOUT_CHANNELS; l <= SISR_LAYOUT_WORLD; l++)
        if (sisr_player_layout_size(p, l) > n) n = sisr_player_layout_size(p, l);
    float *pose = malloc((n ? n : 1) * sizeof *pose);
    double ft = sisr_player_frame_time(p), last = (double)sisr_player_frames(p);
    static const double at[] = {0, 0.5, 1, 2.25, 17.5, -3, 1e300};
    for (size_t k = 0; pose && k < sizeof at / sizeof *at; k++)
        for (int l = SISR_LAYOUT_CHANNELS; l <= SISR_LAYOUT_WORLD; l++) {
            (void)sisr_player_sample(p, at[k] * ft, l, pose);
            (void)sisr_player_sample(p, (last - at[k]) * ft, l, pose);
        }
    if (pose) (void)sisr_player_frame(p, 0, SISR_LAYOUT_CHANNELS, pose);
    free(pose);
    sisr_player_free(p);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *f = fuzz_open(data, size), *out = fopen("/dev/null", "wb");
    sisr_dctx *d = sisr_dctx_create();
    sisr_archive *a = NULL;
    if (f && out && d) {
        sisr_dctx_set_memlimit(d, 64u << 20);
        sisr_dctx_set_max_output(d, MAX_OUTPUT);
        if (sisr_archive_open(d, f, &a) == SISR_OK) {
            (void)sisr_archive_indexed(a);
            (void)sisr_archive_overhead(a);
            /* the groups lie end to end in the file, so the count is bounded by its size */
            for (size_t i = 0; i < sisr_archive_clips(a); i++) clip(a, i, out);
            (void)sisr_archive_bytes_read(a);
            sisr_archive_close(a);
        }
    }
    sisr_dctx_free(d);
    if (out) fclose(out);
    if (f) fclose(f);
    return 0;
}
