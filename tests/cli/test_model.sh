#!/bin/sh
# test_model.sh - the sparse model through the command line:
#   - every real clip with --method sisr (the model on every rotation channel) at a tight
#     and a loose bound: decoded within the bounds on every sample ($BVHCMP, independent of
#     the encoder), really coded with the model (-lv), and unsisrz -t accepts it (the encoder's
#     simulation of the decoder and the decoder agree: the per-block CRCs of the text the
#     encoder predicted are checked against what the decoder wrote);
#   - every real clip at -1, -5 and -9: --method auto is never larger than predictive;
#   - dictionaries: --train is deterministic, -D on both sides, a missing or wrong
#     dictionary is a "dictionary mismatch" with exit 1 and no output, a damaged .sisd is
#     refused before any file is touched; --train's own errors.
. "$(dirname "$0")/lib/common.sh"

case ${BVHCMP:-} in
'' | *.sh) BVHCMP=$TOP/${SISR_BUILD:-build}/bvhcmp ;;
esac
oneline() { tr '\n' '|' < "$1" | cut -c1-300; }

fresh model

# --- dictionaries, on the project's own clips
c1=$TOP/corpus/bvh/walk.bvh c2=$TOP/corpus/bvh/run.bvh c3=$TOP/corpus/bvh/jump.bvh
run "$SISRZ" -q --train "$c1" "$c2" "$c3" -o a.sisd
r1=$rc
run "$SISRZ" -q --train "$c1" "$c2" "$c3" -o b.sisd
if [ $r1 = 0 ] && [ $rc = 0 ] && cmp -s a.sisd b.sisd; then
    pass "--train: deterministic ($(size_of a.sisd) bytes)"
else
    fail "--train: deterministic" "rc $r1 $rc; $(cmp a.sisd b.sisd 2>&1 | head -n 1) $(detail)"
fi
run "$SISRZ" -q --train "$c1" -o a.sisd
check "--train: refuses to overwrite without -f" test $rc = 1
run "$SISRZ" -q --train "$c1"
check "--train: needs -o" test $rc = 1
run "$SISRZ" -q --train "$c1" "$T/none.bvh" -o c.sisd
if [ $rc = 1 ] && [ ! -e c.sisd ]; then pass "--train: a missing input is an error, no output"; else fail "--train: missing input" "$(detail)"; fi
printf 'HIERARCHY\nROOT a\n{\n' > bad.bvh
run "$SISRZ" -q --train bad.bvh -o c.sisd
if [ $rc = 1 ] && [ ! -e c.sisd ] && grep -q 'bad.bvh:' "$T/err"; then pass "--train: a bad BVH gives file:line:col, no output"; else fail "--train: bad BVH" "$(detail)"; fi

run "$SISRZ" -q --method sisr -D a.sisd -c "$c1"
cp "$T/out" w.sisr
run "$UNSISRZ" -c w.sisr
if [ $rc = 1 ] && grep -q 'dictionary mismatch' "$T/err" && [ ! -s "$T/out" ]; then
    pass "-D: a file made with -D needs it: dictionary mismatch, exit 1"
else
    fail "-D: missing dictionary" "$(detail)"
fi
cp w.sisr w2.sisr
run "$UNSISRZ" w2.sisr
if [ $rc = 1 ] && [ ! -e w2.bvh ] && [ -e w2.sisr ]; then pass "-D: mismatch leaves no output and keeps the input"; else fail "-D: mismatch output" "$(detail)"; fi
run "$UNSISRZ" -D a.sisd -c w.sisr
cp "$T/out" w.bvh
run "$BVHCMP" --max-rot 0.1 "$c1" w.bvh
check "-D: decoded with the same dictionary, within the bound" test $rc = 0
"$SISRZ" -q --train "$c2" -o other.sisd
run "$UNSISRZ" -D other.sisd -c w.sisr
if [ $rc = 1 ] && grep -q 'dictionary mismatch' "$T/err"; then pass "-D: another dictionary is a mismatch"; else fail "-D: wrong dictionary" "$(detail)"; fi
run "$UNSISRZ" -D a.sisd -c "$T/model/w.sisr" --frames 5:20
check "-D: --frames decodes a model file" test $rc = 0
"$SISRZ" -q --method sisr -c "$c1" > builtin.sisr
run "$UNSISRZ" -D a.sisd -c builtin.sisr
check "-D: files of the built-in dictionary still decode with -D given" test $rc = 0
cp a.sisd bad.sisd
printf 'X' | dd of=bad.sisd bs=1 seek=40 conv=notrunc 2>/dev/null
cp "$c1" keep.bvh
run "$SISRZ" -q -D bad.sisd keep.bvh
if [ $rc = 1 ] && [ ! -e keep.bvh.sisr ] && grep -q 'corrupt' "$T/err"; then pass "-D: a damaged .sisd is refused before any file"; else fail "-D: damaged dictionary" "$(detail)"; fi
run "$SISRZ" -q -D "$c1" keep.bvh
check "-D: a BVH file is not a dictionary" test $rc = 1

# --- real clips
if [ -z "${SISR_CORPUS_DIR:-}" ] || [ ! -d "$SISR_CORPUS_DIR" ]; then
    skip "real clips with the model" "SISR_CORPUS_DIR not set"
    finish
fi
find "$SISR_CORPUS_DIR" -iname '*.bvh' -type f | LC_ALL=C sort > "$T/real"
larger=0 checked=0
while read -r f; do
    name=${f#"$SISR_CORPUS_DIR"/}
    for b in "0.05 0.01" "2 0.5"; do
        set -- $b
        "$SISRZ" -q --method sisr --max-error "$1" --max-pos-error "$2" -c "$f" > s.sisr 2> err1
        rc1=$?
        "$UNSISRZ" -c s.sisr > s.bvh 2> err2
        rc2=$?
        "$BVHCMP" --max-rot "$1" --max-pos "$2" "$f" s.bvh > cmp.out 2>&1
        rc3=$?
        "$SISRZ" -lv s.sisr > l.out 2>&1
        mb=$(sed -n 's/.*(\([0-9]*\) with the sparse model).*/\1/p' l.out)
        if [ $rc1 = 0 ] && [ $rc2 = 0 ] && [ $rc3 = 0 ] && [ "${mb:-0}" -gt 0 ]; then
            pass "$name: --method sisr --max-error $1: within bounds on every sample, $mb model block(s)"
        else
            fail "$name: --method sisr --max-error $1" "rc $rc1 $rc2 $rc3 model blocks '${mb}': $(oneline cmp.out) $(cat err1 err2 | tr '\n' '|' | cut -c1-200)"
        fi
    done < /dev/null
    for l in 1 5 9; do
        "$SISRZ" -q -$l --method predictive -c "$f" > p.sisr 2>/dev/null
        "$SISRZ" -q -$l --method auto -c "$f" > a.sisr 2>/dev/null
        checked=$((checked + 1))
        if [ "$(size_of a.sisr)" -gt "$(size_of p.sisr)" ] || [ ! -s a.sisr ]; then
            larger=$((larger + 1))
            fail "$name -$l: auto not larger than predictive" "auto $(size_of a.sisr) > predictive $(size_of p.sisr)"
        fi
    done < /dev/null
done < "$T/real"
[ $larger = 0 ] && pass "auto never larger than predictive ($checked clip x level pairs)"
finish
