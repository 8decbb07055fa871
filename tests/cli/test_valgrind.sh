#!/bin/sh
# test_valgrind.sh - a round trip under valgrind --error-exitcode=1 --leak-check=full: no
# invalid access, no use of uninitialised memory, no definite or indirect leak, in the
# compressor (auto: the sparse model's fitting runs too; lossless) and the decompressor.
# Skipped when valgrind is not installed.
. "$(dirname "$0")/lib/common.sh"

fresh valgrind
if ! command -v valgrind > /dev/null 2>&1; then
    skip "valgrind" "not installed"
    finish
fi
if [ -n "${SISR_SANITIZED:-}" ]; then # make asan/ubsan: sanitizers and valgrind do not mix
    skip "valgrind" "binaries built with a sanitizer"
    finish
fi
VG="valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect"
clip=$TOP/corpus/bvh/walk30_allpos.bvh
for mode in "" "--lossless" "--method sisr"; do
    name="valgrind: sisrz ${mode:-(default)} and unsisrz"
    # shellcheck disable=SC2086
    $VG "$SISRZ" $mode --block-frames 64 -c "$clip" > x.sisr 2> err1
    r1=$?
    $VG "$UNSISRZ" -c x.sisr > x.bvh 2> err2
    r2=$?
    if [ $r1 = 0 ] && [ $r2 = 0 ] && [ -s x.bvh ]; then
        pass "$name: no error, no leak"
    else
        fail "$name" "status $r1 $r2: $(cat err1 err2 | tr '\n' '|' | cut -c1-400)"
    fi
done
finish
