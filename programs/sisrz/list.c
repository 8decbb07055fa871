/*
 * list.c - sisrz -l (see list.h).
 *
 *   frames joints channels    fps duration  original  decoded compressed  ratio mode          name
 *      120      3       15 120.00     1.00     12345    11734       2345 5.26:1 max 0.1 deg, ... clip.sisr
 *
 * "decoded" is the size of the BVH file unsisrz writes (the index knows it before decoding:
 * what --max-output compares).
 *
 * -lv adds, under each line, what the header says beyond the table: frame time as written,
 * End Sites, blocks, checksum, the bounds and the stored original name.
 */
#include "list.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "msg.h"
#include "progress.h"

static unsigned listed;
static int force_total;
static uint64_t tot_frames, tot_orig, tot_comp, tot_dec;
static double tot_duration;

static void header(void)
{
    printf("%8s %6s %8s %8s %10s %12s %12s %12s %9s  %-26s %s\n", "frames", "joints", "channels",
           "fps", "duration", "original", "decoded", "compressed", "ratio", "mode", "name");
}

/* Seconds or frames per second in the table: two decimals, or 4 significant digits once that
 * would not fit the column (a Frame Time: of 1e300 is a valid, if odd, header). */
static void table_number(char *buf, size_t size, double v)
{
    if (v < 1e7)
        snprintf(buf, size, "%.2f", v);
    else
        snprintf(buf, size, "%.4g", v);
}

static void ratio_text(char *buf, size_t size, uint64_t orig, uint64_t comp)
{
    if (comp > 0)
        snprintf(buf, size, "%.2f:1", (double)orig / (double)comp);
    else
        snprintf(buf, size, "-");
}

/* One table line (and with -v the details under it) for a clip described by info. */
static void list_row(const cli_options *opt, const sisr_info *info, const char *name)
{
    char fps[32], dur[32], ratio[32], mode[96];
    double duration;

    if (info->frame_time > 0 && isfinite(info->frame_time)) {
        table_number(fps, sizeof fps, 1.0 / info->frame_time);
        duration = (double)info->frames * info->frame_time;
        table_number(dur, sizeof dur, duration);
    } else {
        snprintf(fps, sizeof fps, "-");
        snprintf(dur, sizeof dur, "-");
        duration = 0;
    }
    ratio_text(ratio, sizeof ratio, info->original_size, info->compressed_size);
    if (info->lossless)
        snprintf(mode, sizeof mode, "lossless");
    else if (info->max_fk_error > 0) {
        int k = snprintf(mode, sizeof mode, "fk %.4g cm%s", info->max_fk_error * info->cm_per_unit,
                         info->units_guessed ? " (unit guessed)" : "");
        if (info->mean_error > 0 && k > 0 && (size_t)k < sizeof mode)
            snprintf(mode + k, sizeof mode - (size_t)k, ", mean %g deg", info->mean_error);
    } else if (info->mean_error > 0)
        snprintf(mode, sizeof mode, "mean %g deg, max %g", info->mean_error, info->max_error);
    else
        snprintf(mode, sizeof mode, "max %g deg, %g units", info->max_error, info->max_pos_error);

    if (listed == 0)
        header();
    printf("%8llu %6u %8u %8s %10s %12llu %12llu %12llu %9s  %-26s %s\n",
           (unsigned long long)info->frames, info->joints, info->channels, fps, dur,
           (unsigned long long)info->original_size, (unsigned long long)info->output_size,
           (unsigned long long)info->compressed_size, ratio, mode, name);
    if (opt->verbose) {
        printf("    format version:  %u\n", info->format_version);
        printf("    original name:   %s\n", info->original_name && *info->original_name ?
               info->original_name : "(none)");
        printf("    frame time:      %s s\n", info->frame_time_text ? info->frame_time_text : "");
        printf("    end sites:       %u\n", info->end_sites);
        printf("    blocks:          %u (%u with the sparse model)\n", info->blocks, info->model_blocks);
        printf("    method:          %s\n", info->method == SISR_METHOD_PREDICTIVE ? "predictive" :
               info->method == SISR_METHOD_SISR ? "sisr" : "auto");
        if (info->dict_id)
            printf("    dictionary:      %08lx\n", (unsigned long)info->dict_id);
        else
            printf("    dictionary:      none\n");
        printf("    checksum:        %08lx (CRC-32 of the decoded BVH)\n", (unsigned long)info->checksum);
        if (!info->lossless && info->mean_error > 0)
            printf("    coding:          transform, mean rotation error %g deg (SPEC.md 6.10)\n",
                   info->mean_error);
        if (info->playback)
            printf("    coding:          playback (SPEC.md 6.12)\n");
        if (info->lossless && info->lossless_zeros)
            printf("    coding:          lossless, padded decimals coded as held (SPEC.md 6.7)\n");
        if (info->lossless)
            printf("    bounds:          none (lossless)\n");
        else if (info->max_fk_error > 0) {
            printf("    world space:     every joint and End Site within %g units = %g cm\n",
                   info->max_fk_error, info->max_fk_error * info->cm_per_unit);
            printf("    length unit:     %g cm (%s)\n", info->cm_per_unit,
                   info->units_guessed ? "guessed from the skeleton's size" : "given with --units");
            printf("    bounds:          per channel, at most rotation %g deg, position %g units\n",
                   info->max_error, info->max_pos_error);
        } else
            printf("    bounds:          rotation %g deg, position %g units\n", info->max_error,
                   info->max_pos_error);
    }
    listed++;
    tot_frames += info->frames;
    tot_orig += info->original_size;
    tot_comp += info->compressed_size;
    tot_dec += info->output_size;
    tot_duration += duration;
}

void list_file(const cli_options *opt, sisrz_in *in)
{
    sisr_dctx *dctx = sisr_dctx_create();
    sisr_info info;
    int rc;

    if (!dctx) {
        msg_error("%s: %s", in->name, sisr_error_name(SISR_E_NOMEM));
        return;
    }
    if (opt->have_memlimit)
        sisr_dctx_set_memlimit(dctx, opt->memlimit);
    sisr_dctx_set_callbacks(dctx, msg_lib_callback, NULL, (void *)in->name);
    memset(&info, 0, sizeof info);
    rc = sisr_get_info(dctx, in->fp, &info);
    if (rc != SISR_OK) {
        msg_lib_error(in->name, rc, sisr_dctx_message(dctx), 0);
        sisr_dctx_free(dctx);
        return;
    }
    if (info.compressed_size == 0 && in->path && S_ISREG(in->st.st_mode))
        info.compressed_size = (uint64_t)in->st.st_size;
    list_row(opt, &info, in->name);
    sisr_dctx_free(dctx);
}

void list_archive(const cli_options *opt, const char *archive_name, sisr_dctx *dctx, sisr_archive *a)
{
    size_t n = sisr_archive_clips(a);
    for (size_t i = 0; i < n; i++) {
        sisr_info info;
        int rc = sisr_archive_info(a, i, &info);
        sisr_clip_entry e;
        sisr_archive_entry(a, i, &e);
        if (rc != SISR_OK) {
            char where[4200];
            snprintf(where, sizeof where, "%s: %s", archive_name, e.name);
            msg_lib_error(where, rc, sisr_dctx_message(dctx), 0);
            continue;
        }
        list_row(opt, &info, e.name);
    }
    /* what is in no clip (header, dictionaries, index) counts in the total */
    tot_comp += sisr_archive_overhead(a);
    force_total = 1; /* an archive always gets a total line */
}

void list_finish(const cli_options *opt)
{
    char dur[32], ratio[32], files[32];

    (void)opt;
    if (listed < 2 && !force_total)
        return;
    table_number(dur, sizeof dur, tot_duration);
    ratio_text(ratio, sizeof ratio, tot_orig, tot_comp);
    snprintf(files, sizeof files, "(%u clips)", listed);
    printf("%8llu %6s %8s %8s %10s %12llu %12llu %12llu %9s  %-26s %s\n",
           (unsigned long long)tot_frames, "", "", "", dur, (unsigned long long)tot_orig,
           (unsigned long long)tot_dec, (unsigned long long)tot_comp, ratio, files, "(total)");
}
