#!/bin/sh
# test_pinned.sh - the bytes sisrz writes for the sample clips at every preset, lossless, the
# sparse model and archives are the pinned ones (tests/pinned.sha256): any change of output
# bytes is a deliberate format or encoder change, made with the pins (tools/pin_bytes.sh says
# how), never an accident of a refactoring.
. "$(dirname "$0")/lib/common.sh"

fresh pinned
if ! command -v sha256sum > /dev/null; then skip "pinned bytes" "no sha256sum"; finish; fi
sh "$TOP/tools/pin_bytes.sh" "$SISRZ" "$TOP/corpus/bvh" > now.txt 2> "$T/err"
n=$(wc -l < "$TOP/tests/pinned.sha256" | tr -d ' ')
check "pinned bytes: $n files, every one as pinned" cmp -s now.txt "$TOP/tests/pinned.sha256"
if ! cmp -s now.txt "$TOP/tests/pinned.sha256"; then
    diff "$TOP/tests/pinned.sha256" now.txt | grep '^>' | head -5 | while read -r _ _ clip opts; do
        fail "pinned: $clip $opts" "the output bytes changed"
    done
fi
finish
