/*
 * sisr_analyze.c - sisr-analyze: action analysis with the sparse representation (paper
 * sections 5.4 and 5.5): segments, features, retrieval, the paper's evaluation and the
 * coordination measure; and fk-error, where the world-space error of a decoded clip goes.
 * Dispatches to the subcommands of cmd_*.c.
 */
#include <stdio.h>
#include <string.h>

#include <cblas.h>

#include "cmd.h"
#include "fileio.h"
#include "msg.h"
#include "sisr.h"

static void usage(FILE *out)
{
    fputs("Usage: sisr-analyze COMMAND [OPTION]... ARGS\n"
          "Action analysis with sisr's sparse representation (one activation per joint and\n"
          "action segment, paper sections 5.4 and 5.5).\n\n"
          "Commands:\n"
          "  segments FILE.bvh         the action segments (table; --svg: envelopes and cuts)\n"
          "  features SOURCE...        one feature vector per segment, as CSV\n"
          "  retrieve QUERY.bvh --in SOURCE   the most similar clips or segments, ranked\n"
          "  eval --manifest TSV SOURCE...    Bullseye retrieval and kNN classification,\n"
          "                            sisr against PCA and sparse PCA\n"
          "  coordination FILE.bvh     activation alignment score and approximation error\n"
          "  explain -o DIR FILE.bvh...  the dictionary and each clip's activations as CSV\n"
          "                            and SVG (what sisrz --explain did)\n"
          "  fk-error ORIG.bvh DECODED  where a decoded clip's world-space error goes: per\n"
          "                            joint and frame, against a bound (-o: SVG)\n\n"
          "A SOURCE is a BVH file, a directory (every .bvh below it) or a .sisr archive.\n"
          "'sisr-analyze COMMAND --help' describes a command.\n", out);
}

int main(int argc, char **argv)
{
    /* one BLAS thread (PCA): the same input gives the same numbers on any machine; set
     * before any other thread exists */
    openblas_set_num_threads(1);
    msg_set_progname("sisr-analyze");
    fileio_init(); /* output temporaries are removed on SIGINT, SIGTERM, SIGHUP */
    if (argc < 2) {
        usage(stderr);
        return 1;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(cmd, "-V") == 0 || strcmp(cmd, "--version") == 0) {
        printf("sisr-analyze %s\n", SISR_VERSION_STRING);
        return 0;
    }
    static const struct {
        const char *name;
        int (*run)(int, char **);
    } cmds[] = {{"segments", cmd_segments}, {"features", cmd_features}, {"retrieve", cmd_retrieve},
                {"eval", cmd_eval},         {"coordination", cmd_coordination},
                {"explain", cmd_explain},   {"fk-error", cmd_fk_error}};
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
        if (strcmp(cmd, cmds[i].name) == 0) return cmds[i].run(argc - 1, argv + 1);
    an_error("unknown command '%s'", cmd);
    fputs("Try 'sisr-analyze --help' for more information.\n", stderr);
    return 1;
}
