/*
 * labels.h - action labels for the evaluation, from a corpus MANIFEST.tsv (tab-separated,
 * a header line naming the columns, among them "path" and "label"; ../shared/corpus has one).
 *
 * The corpus labels are free text ("walk", "slow walk", "run/jog", "dance - expressive arms,
 * pirouette", "soccer - kick ball", ...).  an_action_class maps one to a class by the first
 * class word that occurs in it, case-insensitively:
 *     walk | run, jog, dash -> run | jump | dance | box, punch, strike -> box | kick
 * and to none (the clip is left out) when no word occurs.  The paper's classes (walking,
 * marching, running, salsa) are not all in the corpus; these are the ones it has.
 */
#ifndef SISR_ANALYZE_LABELS_H
#define SISR_ANALYZE_LABELS_H

#include <stddef.h>

typedef struct {
    char **path, **label;
    size_t n;
} an_manifest;

/* Returns 0, or -1 with err set ("FILE:LINE: ..."). */
int an_manifest_read(const char *file, an_manifest *m, char *err, size_t errlen);
void an_manifest_free(an_manifest *m);

/* The label of a clip: the entry whose path equals `name` or ends it after a '/' (so that
 * "/tmp/corpus/cmu_daz/02_01.bvh" and an archive member "cmu_daz/02_01.bvh" both find
 * "cmu_daz/02_01.bvh").  NULL when none. */
const char *an_manifest_label(const an_manifest *m, const char *name);

#define AN_NCLASSES 6
/* The class names, in class order. */
extern const char *const an_class_names[AN_NCLASSES];
/* The class of a label (0..AN_NCLASSES-1) or -1. */
int an_action_class(const char *label);

#endif
