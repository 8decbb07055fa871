#!/bin/sh
# test_experiments.sh - the tools of `make experiments` (tools/*.c: paper_repro,
# sparse_experiment, segment_dump, svgplot_demo) still build against the library and run on
# the sample clips, so that the measurements in bench/ stay reproducible.
. "$(dirname "$0")/lib/common.sh"

fresh experiments
: "${SISR_CC:=cc}"
for t in paper_repro sparse_experiment segment_dump svgplot_demo; do
    # shellcheck disable=SC2086
    if (cd "$TOP" && $SISR_CC $SISR_CFLAGS -o "$T/experiments/$t" "tools/$t.c" programs/common/svgplot.c $SISR_LDLIBS) 2> err; then
        pass "experiments: $t builds"
    else
        fail "experiments: $t builds" "$(tr '\n' '|' < err | cut -c1-300)"
    fi
done
C=$TOP/corpus/bvh
run ./segment_dump -q "$C/walk.bvh"
check "segment_dump: the cuts of walk.bvh" sh -c "[ $rc = 0 ] && grep -q 'cuts,' '$T/out'"
run ./svgplot_demo plots
check "svgplot_demo: four plots" sh -c "[ $rc = 0 ] && [ \$(ls plots/*.svg | wc -l) = 4 ]"
run ./paper_repro -i 1 --max-frames 120 --sweep 1 -t "$C/walk.bvh" -w "$C/jump.bvh"
check "paper_repro: Tables 1 and 2 of a one-alternation run" sh -c "[ $rc = 0 ] && grep -q 'Table 1' '$T/out' && grep -q 'Table 2' '$T/out'"
run ./sparse_experiment -h
check "sparse_experiment: answers (usage)" sh -c "grep -q 'usage' '$T/err'"
finish
