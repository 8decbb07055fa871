#!/usr/bin/env bash
# decoder_only.sh - the decoder built without encoder-only code (make check-decoder) decodes
# what sisrz writes, byte for byte like unsisrz.
# Environment (from tests/run.sh): SISRZ, UNSISRZ, DECODER_ONLY, SISR_TMP, SISR_TOP.
set -u
tmp=${SISR_TMP:-$(mktemp -d)}
top=${SISR_TOP:-.}
if [ -z "${DECODER_ONLY:-}" ] || [ ! -x "$DECODER_ONLY" ]; then
    echo "SKIP decoder_only: build/decoder_only not built (make check-decoder)"
    exit 0
fi
# the last two: coded with the sparse model (MODEL_BLOCK sections), which the decoder
# reconstructs without the encoder's fitting code
for spec in walk: walk30_allpos: walk:sisr run:sisr; do
    clip=$top/corpus/bvh/${spec%%:*}.bvh method=${spec#*:}
    name=decoder_only/$(basename "$clip" .bvh)${method:+ --method $method}
    if ! "$SISRZ" ${method:+--method "$method"} -c "$clip" >"$tmp/x.sisr" 2>"$tmp/err"; then
        echo "FAIL $name: sisrz -c failed: $(head -n 2 "$tmp/err")"
        continue
    fi
    if ! "$UNSISRZ" -c "$tmp/x.sisr" >"$tmp/ref.bvh" 2>"$tmp/err"; then
        echo "FAIL $name: unsisrz -c failed: $(head -n 2 "$tmp/err")"
        continue
    fi
    if ! "$DECODER_ONLY" <"$tmp/x.sisr" >"$tmp/dec.bvh" 2>"$tmp/err"; then
        echo "FAIL $name: decoder_only failed: $(head -n 2 "$tmp/err")"
        continue
    fi
    if cmp -s "$tmp/ref.bvh" "$tmp/dec.bvh"; then
        echo "PASS $name: same output as unsisrz"
    else
        echo "FAIL $name: output differs from unsisrz ($(cmp "$tmp/ref.bvh" "$tmp/dec.bvh" 2>&1 | head -n 1))"
    fi
done
