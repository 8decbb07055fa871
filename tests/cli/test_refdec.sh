#!/bin/sh
# test_refdec.sh - doc/reference_decoder/refdec.c, a decoder written from SPEC.md alone (it
# shares no code with the library), against the conformance files and against unsisrz:
#   - it compiles on its own (C11, libzstd, libm);
#   - every file of tests/conformance (its README's table): good files decode to the named BVH
#     and to what unsisrz writes, byte for byte; bad and unsupported ones exit 1, write
#     nothing and name the error class of SPEC.md 9;
#   - files made here with $SISRZ from corpus/bvh (every preset, lossless, blocks of 16,
#     --method predictive and sisr, a trained dictionary, a world-space bound (CLIP flag FK),
#     the playback coding (flags2 PLAYBACK: presets, blocks of 16, a world-space bound),
#     a mean-error target (CLIP flag TRANSFORM, with and without corrections, with the sparse
#     model in front, under a world-space bound: flags TRANSFORM and FK), CRLF and
#     CR-only input, archives with and without an embedded dictionary) decode to what
#     $UNSISRZ -c writes;
#   - a few real clips of $SISR_CORPUS_DIR when it is set.
# The built-in dictionary that every --method auto or sisr file names is SPEC.md's Appendix A:
# refdec is given it with -D, taken from SPEC.md itself (so SPEC.md alone is enough).
. "$(dirname "$0")/lib/common.sh"

fresh refdec
RD=$T/refdec.bin
SRC=$TOP/doc/reference_decoder/refdec.c
C=$TOP/tests/conformance
B=$TOP/corpus/bvh

if ${SISR_CC:-cc} -std=c11 -O2 -Wall -ffp-contract=off -o "$RD" "$SRC" -lzstd -lm 2> "$T/err"; then
    pass "refdec: compiles alone (C11, -lzstd -lm)"
else
    rc=1
    fail "refdec: compiles alone (C11, -lzstd -lm)" "$(detail)"
    finish
fi

# the built-in dictionary, exported by the encoder (SPEC.md 13 names it but has no bases)
BUILTIN=$T/builtin.sisd
sed -n '/^-----BEGIN SISD/,/^-----END SISD/p' "$TOP/SPEC.md" | sed '1d;$d' | base64 -d > "$BUILTIN" 2> "$T/err"
check "built-in dictionary: SPEC.md Appendix A holds its image (SHA-256 as stated there)" \
    sh -c "sha256sum < '$BUILTIN' | grep -q '^8b832e4bcb05d6d6292b25e513097a389717c6cd8c936ddfe0a274ee18d6f431'"
# a dictionary of our own, for --method sisr -D
run "$SISRZ" -q --train "$B"/*.bvh -o own.sisd
check "--train: a dictionary of the corpus clips" test "$rc" = 0

# class_re CLASS: the words refdec uses for an error class of SPEC.md 9
class_re() {
    case $1 in
        corrupt) echo 'corrupt' ;;
        truncated) echo 'truncated' ;;
        unsupported) echo 'unsupported' ;;
        'not sisr') echo 'not a \.sisr file' ;;
    esac
}

# ---------------------------------------------------------------- conformance files
rows=0
grep -E '^\| (good|bad|unsupported)/' "$C/README.md" > rows.txt
while IFS='|' read -r _ file expect output _; do
    file=$(echo "$file" | tr -d ' '); expect=$(echo "$expect" | sed 's/^ *//; s/ *$//')
    output=$(echo "$output" | sed 's/^ *//; s/ *$//')
    rows=$((rows + 1))
    f=$C/$file
    if [ ! -f "$f" ]; then fail "$file" "listed in README.md but missing"; continue; fi
    if [ "$expect" = good ]; then
        # shellcheck disable=SC2086 # the output files are words
        set -- $output
        if [ $# -eq 1 ]; then
            run "$RD" -D "$BUILTIN" "$f"
            mv "$T/out" r.out
            "$UNSISRZ" -c "$f" > u.out 2> /dev/null
            check "refdec $file: decodes to $1 and to unsisrz's output, byte for byte" \
                sh -c "[ $rc = 0 ] && cmp -s r.out '$C/$1' && cmp -s r.out u.out"
        else # an archive: each clip by its name (the part after the first '.')
            run "$RD" -l "$f"
            want=$(for o in "$@"; do echo "${o#*.}"; done)
            check "refdec $file: -l lists its clips" sh -c "[ $rc = 0 ] && [ \"\$(cat '$T/out')\" = '$want' ]"
            for o in "$@"; do
                clip=${o#*.}
                run "$RD" -D "$BUILTIN" --clip "$clip" "$f"
                mv "$T/out" r.out
                "$UNSISRZ" -c --clip "$clip" "$f" > u.out 2> /dev/null
                check "refdec $file: clip $clip decodes to $o and to unsisrz's output" \
                    sh -c "[ $rc = 0 ] && cmp -s r.out '$C/$o' && cmp -s r.out u.out"
            done
        fi
        continue
    fi
    re=$(class_re "$expect")
    run "$RD" -D "$BUILTIN" "$f"
    check "refdec $file: exit 1, '$expect', nothing written" \
        sh -c "[ $rc = 1 ] && grep -qiE '$re' '$T/err' && [ ! -s '$T/out' ]"
done < rows.txt
check "refdec: the conformance README lists files ($rows rows)" test "$rows" -ge 20

# an unknown optional section is skipped whatever its size, not held (SPEC.md 4, 8)
run "$RD" --memlimit 1048576 -D "$BUILTIN" "$C/good/optional-section.sisr"
check "refdec good/optional-section.sisr: skipped under --memlimit 1M (1.2 MB section)" \
    sh -c "[ $rc = 0 ] && cmp -s '$T/out' '$C/good/lossy.bvh'"
# the memory a block needs, 96 (C + 1) n + P (SPEC.md 8), refused before decoding
run "$RD" --memlimit 200000 -D "$BUILTIN" "$C/good/lossy.sisr"
check "refdec: a memory limit below the clip's need is 'memory limit', nothing written" \
    sh -c "[ $rc = 1 ] && grep -qi 'memory limit' '$T/err' && [ ! -s '$T/out' ]"
# a dictionary the decoder does not know: refused before any block (SPEC.md 5.2)
run "$RD" "$C/good/lossy.sisr"
check "refdec: a clip naming an unknown dictionary is a 'dictionary mismatch'" \
    sh -c "[ $rc = 1 ] && grep -qi 'dictionary mismatch' '$T/err' && [ ! -s '$T/out' ]"

# ---------------------------------------------------------------- files made here
# same NAME FILE [OPTIONS...]: refdec and unsisrz -c decode FILE (with OPTIONS) alike
same() {
    _n=$1 _f=$2; shift 2
    "$UNSISRZ" -c "$@" "$_f" > u.out 2> u.err
    _urc=$?
    "$RD" -D "$BUILTIN" "$@" "$_f" > r.out 2> "$T/err"
    rc=$?
    if [ $_urc = 0 ] && [ $rc = 0 ] && cmp -s u.out r.out; then
        pass "refdec $_n: same output as unsisrz ($(size_of r.out) bytes)"
    else
        fail "refdec $_n: same output as unsisrz" "unsisrz rc=$_urc $(tr '\n' '|' < u.err | cut -c1-200); refdec $(detail)"
    fi
}
# made NAME BVH SISRZ-OPTIONS... [-- DECODER-OPTIONS...]: encode BVH, then compare
made() {
    _n=$1 _b=$2; shift 2
    _enc='' _dec='' _side=enc
    for _a in "$@"; do
        if [ "$_a" = -- ]; then _side=dec; continue; fi
        if [ $_side = enc ]; then _enc="$_enc $_a"; else _dec="$_dec $_a"; fi
    done
    # shellcheck disable=SC2086 # the options are words
    "$SISRZ" -q $_enc -c "$_b" > m.sisr 2> "$T/err"
    rc=$?
    if [ $rc -gt 2 ] || [ ! -s m.sisr ]; then fail "refdec $_n: encode" "$(detail)"; return; fi
    # shellcheck disable=SC2086
    same "$_n" m.sisr $_dec
}

for f in "$B"/*.bvh; do
    b=$(basename "$f" .bvh)
    for p in 1 2 3 4 5 6 7 8 9; do made "$b -$p" "$f" -$p; done
    made "$b --lossless" "$f" --lossless
    made "$b --lossless --block-frames 16" "$f" --lossless --block-frames 16
    made "$b --block-frames 16" "$f" --block-frames 16
    made "$b --method predictive" "$f" --method predictive
    made "$b --method sisr" "$f" --method sisr
    made "$b --method sisr --block-frames 16 -9" "$f" --method sisr --block-frames 16 -9
    made "$b -D own.sisd --method sisr" "$f" -D own.sisd --method sisr -- -D own.sisd
    made "$b -D own.sisd (auto)" "$f" -D own.sisd -- -D own.sisd
    # a world-space bound (SPEC.md 5.1 flag FK, 5.2 the block step scale, 10.1)
    made "$b --max-fk-error 1cm" "$f" --max-fk-error 1cm
    made "$b --max-fk-error 0.5 --block-frames 16" "$f" --max-fk-error 0.5 --block-frames 16
    made "$b --max-fk-error 2 --method sisr --block-frames 16" "$f" --max-fk-error 2 --method sisr --block-frames 16
    # the playback coding (SPEC.md 5.1 flags2 PLAYBACK, 6.12)
    made "$b --playback" "$f" --playback
    made "$b --playback -9 --block-frames 16" "$f" --playback -9 --block-frames 16
    made "$b --playback -1" "$f" --playback -1
    made "$b --playback --max-fk-error 0.5 --block-frames 16" "$f" --playback --max-fk-error 0.5 --block-frames 16
    # a mean-error target (SPEC.md 5.1 flag TRANSFORM, 5.2 the block's g, L, rho, 6.10, 10.2);
    # --max-error 0.5 under --mean-error 0.25 makes the predictive coder win in a TRANSFORM
    # clip (10.2); --max-error 0.6 leaves the transform with corrections (6.10) in mixed joints
    made "$b --mean-error 0.05" "$f" --mean-error 0.05
    made "$b --mean-error 1" "$f" --mean-error 1
    made "$b --mean-error 0.25 --max-error 0.5" "$f" --mean-error 0.25 --max-error 0.5
    made "$b --mean-error 0.25 --max-error 0.6" "$f" --mean-error 0.25 --max-error 0.6
    # with a world-space bound too (flags TRANSFORM and FK, sisr 0.5)
    made "$b --mean-error 0.1 --max-fk-error 1cm" "$f" --mean-error 0.1 --max-fk-error 1cm
    made "$b --mean-error 0.25 --max-fk-error 0.5 --block-frames 16" "$f" --mean-error 0.25 --max-fk-error 0.5 --block-frames 16
    made "$b --mean-error 0.5 --block-frames 16" "$f" --mean-error 0.5 --block-frames 16
    # ... with the sparse model in front of the transform (MODEL_BLOCKs of a TRANSFORM clip)
    made "$b --mean-error 0.25 --method sisr" "$f" --mean-error 0.25 --method sisr
    made "$b --mean-error 0.1 --max-error 0.3 --method sisr --block-frames 64" "$f" --mean-error 0.1 --max-error 0.3 --method sisr --block-frames 64
done

# values padded past their decimals, lossless: flag ZEROS (SPEC.md 6.7), with an integer
# first frame in some channels (coded at its own exponent) and blocks of 16
for f in walk run; do
    awk 'm { out = ""; for (i = 1; i <= NF; i++) { v = $i; if (index(v, ".")) v = v "00";
             if (NR == fl + 1 && i % 3 == 0) v = sprintf("%d", 10 * v); out = out (i > 1 ? " " : "") v }
             print out; next } { print } /^Frame Time/ { m = 1; fl = NR }' "$B/$f.bvh" > $f-padded.bvh
    made "$f padded --lossless (ZEROS)" $f-padded.bvh --lossless
    made "$f padded --lossless --block-frames 16 (ZEROS)" $f-padded.bvh --lossless --block-frames 16
done

# line endings: CRLF and CR-only input (SPEC.md 5.1 flags CRLF, CR)
sed 's/$/\r/' "$B/walk.bvh" > walk-crlf.bvh
tr '\n' '\r' < "$B/run.bvh" > run-cr.bvh
for f in walk-crlf.bvh run-cr.bvh; do
    made "$f" "$f"
    made "$f --lossless" "$f" --lossless
    made "$f --method sisr --block-frames 16" "$f" --method sisr --block-frames 16
    made "$f --playback --block-frames 16" "$f" --playback --block-frames 16
done
# from a pipe: FRAMES_EXACT clear, the header's frame count from CLIP_END
"$SISRZ" -q < "$B/jump.bvh" | cat > pipe.sisr
same "jump.bvh through a pipe (no FRAMES_EXACT)" pipe.sisr

# archives: shared skeletons (PREFIX_REF), an embedded dictionary (--train), an append
mkdir -p arc/sub && cp "$B"/*.bvh arc/ && cp walk-crlf.bvh run-cr.bvh arc/sub/
(cd arc && "$SISRZ" -q -o ../a.sisr walk.bvh run.bvh jump.bvh walk30_allpos.bvh sub/walk-crlf.bvh sub/run-cr.bvh) 2> "$T/err"
(cd arc && "$SISRZ" -q --train -o ../t.sisr walk.bvh run.bvh jump.bvh walk30_allpos.bvh) 2>> "$T/err"
(cd arc && "$SISRZ" -q --lossless -o ../l.sisr walk.bvh sub/walk-crlf.bvh) 2>> "$T/err"
cp "$B/jump.bvh" arc/new.bvh && cp a.sisr ap.sisr && (cd arc && "$SISRZ" -q --append -o ../ap.sisr new.bvh) 2>> "$T/err"
for a in a t l ap; do
    if [ ! -s $a.sisr ]; then fail "refdec archive $a.sisr: encode" "$(detail)"; continue; fi
    run "$RD" -l $a.sisr
    cp "$T/out" list.txt
    check "refdec archive $a.sisr: -l ($(wc -l < list.txt | tr -d ' ') clips)" sh -c "[ $rc = 0 ] && [ -s list.txt ]"
    while read -r p; do
        same "archive $a.sisr clip $p" $a.sisr --clip "$p"
    done < list.txt
done
run "$RD" -D "$BUILTIN" a.sisr
check "refdec archive: without --clip an error, nothing written" sh -c "[ $rc = 1 ] && [ ! -s '$T/out' ]"

# damaged made files: the classes of SPEC.md 9
"$SISRZ" -q -c "$B/walk.bvh" > w.sisr
head -c 3000 w.sisr > w-trunc.sisr
run "$RD" -D "$BUILTIN" w-trunc.sisr
check "refdec: a cut file is 'truncated'" sh -c "[ $rc = 1 ] && grep -qi truncated '$T/err'"
cp w.sisr w-flip.sisr && flip_byte w-flip.sisr 2000
run "$RD" -D "$BUILTIN" w-flip.sisr
check "refdec: a flipped byte is 'corrupt'" sh -c "[ $rc = 1 ] && grep -qi corrupt '$T/err'"
"$SISRZ" -q -D own.sisd --method sisr -c "$B/walk.bvh" > wo.sisr
run "$RD" -D "$BUILTIN" wo.sisr
check "refdec: a file of another dictionary without it: 'dictionary mismatch'" \
    sh -c "[ $rc = 1 ] && grep -qi 'dictionary mismatch' '$T/err'"

# ---------------------------------------------------------------- real clips (optional)
if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -d "$SISR_CORPUS_DIR" ]; then
    # SPEC.md 13: the built-in dictionary is `sisrz --train` on the 21 CMU clips
    set -- "$SISR_CORPUS_DIR"/cmu*/*.bvh
    if [ $# = 21 ] && [ -f "$1" ]; then
        run "$SISRZ" -q -T 1 --train "$@" -o cmu21.sisd
        run "$RD" -D cmu21.sisd "$C/good/model.sisr"
        check "SPEC.md 13: --train on the 21 CMU clips gives the built-in dictionary" \
            sh -c "[ $rc = 0 ] && cmp -s '$T/out' '$C/good/model.bvh'"
    else
        skip "SPEC.md 13: the built-in dictionary from the 21 CMU clips" "$# CMU clips in SISR_CORPUS_DIR"
    fi
    for d in "$SISR_CORPUS_DIR"/*/; do
        set -- "$d"*.bvh
        [ -f "$1" ] || continue
        n=$(basename "$d")/$(basename "$1")
        made "$n" "$1"
        made "$n --lossless" "$1" --lossless
        made "$n --method sisr --block-frames 16" "$1" --method sisr --block-frames 16
    done
else
    skip "refdec: real clips" "SISR_CORPUS_DIR not set"
fi
finish
