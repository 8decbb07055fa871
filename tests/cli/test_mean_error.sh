#!/bin/sh
# test_mean_error.sh - the mean-error target (--mean-error, the transform coding of SPEC.md
# 6.10 and 10.2), checked by the independent checker $BVHCMP on what unsisrz writes:
#   - on every sample clip (corpus/bvh) and every real clip ($SISR_CORPUS_DIR) at the targets
#     0.05, 0.25 and 1 deg: the mean absolute rotation error within 5 % of the target, and
#     every value within the default hard bound 40 E;
#   - with hard bounds given (--max-error 2 --max-pos-error P, tighter than the wavelet's own
#     errors at 0.25, so corrections are coded): both hold on every value, the mean still on
#     target; with --max-error 0.5 (twice the target: binding everywhere) both hold and the
#     mean is at most 5 % above the target (SPEC.md 10.2: the smaller of the transform and the
#     predictive coder under that bound, which may be more accurate than asked);
#   - the sparse model in front of the transform (--method sisr): the same;
#   - with a world-space bound (--max-fk-error, flags TRANSFORM and FK, SPEC.md 10.2): every
#     joint and End Site of every frame within the bound the file promises (sisrz -lv, checked
#     by $BVHCMP's own forward kinematics) and the mean at most 5 % above the target, on
#     every clip at 1cm with 0.25 deg (the world-space bound binds on most clips: the mean
#     lands below) and at 5cm with 0.05 deg (the mean binds: within 5 %);
#   - edge cases: 1 and 2 frames, constant channels, angles that wrap across +-180 and Euler
#     triples that flip, blocks of 16 frames;
#   - determinism (-T 1 and -T 2 give the same bytes), -l names the target, and the options
#     that cannot combine with it (--lossless) or bad values are refused
#     (exit 1, nothing written).
. "$(dirname "$0")/lib/common.sh"

fresh mean_error

case ${BVHCMP:-} in
'' | *.sh) BVHCMP=$TOP/${SISR_BUILD:-build}/bvhcmp ;;
esac
if ! [ -x "$BVHCMP" ]; then
    skip "mean error" "no checker ($BVHCMP)"
    finish
fi

# within TARGET MEAN: |MEAN - TARGET| <= 5 % of TARGET; with AT_MOST=1, MEAN <= 1.05 TARGET
within() {
    awk -v t="$1" -v m="$2" -v up="${AT_MOST:-0}" 'BEGIN { d = m - t; if (d < 0 && up) d = 0; if (d < 0) d = -d; exit !(m != "" && d <= 0.05 * t) }'
}
field() { tr ' ' '\n' < "$2" | sed -n "s/^$1=//p" | head -n 1; }

# target FILE LABEL E [SISRZ-OPTIONS...] -- [BVHCMP-BOUNDS...]
target() {
    f=$1 name=$2 e=$3
    shift 3
    opts= bounds=
    while [ $# -gt 0 ] && [ "$1" != -- ]; do opts="$opts $1"; shift; done
    [ $# -gt 0 ] && shift
    bounds="$*"
    # shellcheck disable=SC2086
    "$SISRZ" --mean-error "$e" $opts -c "$f" > m.sisr 2> err1
    rc1=$?
    "$UNSISRZ" -c m.sisr > m.bvh 2> err2
    rc2=$?
    # shellcheck disable=SC2086
    "$BVHCMP" $bounds "$f" m.bvh > cmp.out 2>&1
    rc3=$?
    mean=$(field mean_rot cmp.out)
    what="$name: --mean-error $e$opts: mean $([ "${AT_MOST:-0}" = 1 ] && echo 'at most 5 % above' || echo 'within 5 %'), every value within ${bounds:-no bound}"
    if [ $rc1 = 0 ] && [ $rc2 = 0 ] && [ $rc3 = 0 ] && within "$e" "$mean"; then
        pass "$what (mean $mean, max $(field max_rot cmp.out), $(wc -c < m.sisr) bytes)"
    else
        fail "$what" "sisrz rc=$rc1 unsisrz rc=$rc2 bvhcmp rc=$rc3 mean=$mean: $(head -c 300 cmp.out | tr '\n' '|') $(cat err1 err2 | tr '\n' '|' | cut -c1-200)"
    fi
}

# fk_target FILE LABEL E D: --mean-error E --max-fk-error D; every point within the bound in
# file units the file promises (sisrz -lv), the mean within 5 % of E (AT_MOST=1: at most 5 %
# above it)
fk_target() {
    f=$1 name=$2 e=$3 D=$4
    "$SISRZ" --mean-error "$e" --max-fk-error "$D" -c "$f" > m.sisr 2> err1
    rc1=$?
    d=$("$SISRZ" -lv m.sisr 2> /dev/null | sed -n 's/.*world space: .* within \([^ ]*\) units.*/\1/p')
    "$UNSISRZ" -c m.sisr > m.bvh 2> err2
    rc2=$?
    "$BVHCMP" --max-fk "${d:-missing}" "$f" m.bvh > cmp.out 2>&1
    rc3=$?
    mean=$(field mean_rot cmp.out)
    what="$name: --mean-error $e --max-fk-error $D: every point within $d units, mean $([ "${AT_MOST:-0}" = 1 ] && echo 'at most 5 % above' || echo 'within 5 % of') $e"
    if [ $rc1 = 0 ] && [ $rc2 = 0 ] && [ $rc3 = 0 ] && [ -n "$d" ] && within "$e" "$mean"; then
        pass "$what (mean $mean, $(field max_fk cmp.out | sed 's/^/max_fk /'), $(wc -c < m.sisr) bytes)"
    else
        fail "$what" "sisrz rc=$rc1 unsisrz rc=$rc2 bvhcmp rc=$rc3 bound '$d' mean=$mean: $(head -c 300 cmp.out | tr '\n' '|') $(cat err1 err2 | tr '\n' '|' | cut -c1-200)"
    fi
}

clip() {
    for e in 0.05 0.25 1; do
        target "$1" "$2" $e -- --max-rot "$(awk -v e=$e 'BEGIN { print 40 * e }')"
    done
    target "$1" "$2" 0.25 --max-error 2 --max-pos-error 0.05 -- --max-rot 2 --max-pos 0.05
    AT_MOST=1 fk_target "$1" "$2" 0.25 1cm
    fk_target "$1" "$2" 0.05 5cm
    # a hard bound of twice the target binds everywhere: the smallest file that keeps it (the
    # predictive coder's, SPEC.md 10.2) may be more accurate than asked, never less
    AT_MOST=1 target "$1" "$2" 0.25 --max-error 0.5 --max-pos-error 0.05 -- --max-rot 0.5 --max-pos 0.05
}

n=0
for f in "$TOP"/corpus/bvh/*.bvh; do
    [ -e "$f" ] || continue
    clip "$f" "corpus/bvh/$(basename "$f")"
    n=$((n + 1))
done
[ $n = 0 ] && fail "corpus/bvh clips" "no $TOP/corpus/bvh/*.bvh found"

if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -d "$SISR_CORPUS_DIR" ]; then
    find "$SISR_CORPUS_DIR" -iname '*.bvh' -type f | LC_ALL=C sort > "$T/real"
    while read -r f; do
        clip "$f" "real ${f#"$SISR_CORPUS_DIR"/}" < /dev/null
    done < "$T/real"
    if [ -s "$T/real" ]; then
        pass "real clips: $(wc -l < "$T/real" | tr -d ' ') clips checked at 3 targets and with hard bounds"
    else
        fail "real clips" "no *.bvh under SISR_CORPUS_DIR=$SISR_CORPUS_DIR"
    fi
else
    skip "real clips" "SISR_CORPUS_DIR not set"
fi

# --- edge cases: a synthetic clip of one joint triple and a lone angle, F frames, whose
# angles wrap across +-180 (the first), flip between equivalent triples (the middle one beyond
# 90), and hold still (the last)
synth() {
    awk -v F="$1" 'BEGIN {
        print "HIERARCHY"; print "ROOT Hips"; print "{"; print "  OFFSET 0 0 0"
        print "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        print "  JOINT Spine"; print "  {"; print "    OFFSET 0 10 0"; print "    CHANNELS 1 Zrotation"
        print "    End Site"; print "    {"; print "      OFFSET 0 5 0"; print "    }"; print "  }"; print "}"
        print "MOTION"; printf "Frames: %d\n", F; print "Frame Time: 0.033333"
        for (t = 0; t < F; t++) {
            z = 170 + 3 * t; while (z > 180) z -= 360
            x = 60 * sin(t / 7.0); y = 20 * cos(t / 5.0)
            if (int(t / 9) % 2 == 1) { z = z + 180; if (z > 180) z -= 360; x = 180 - x; if (x > 180) x -= 360; y = y + 180; if (y > 180) y -= 360 }
            printf "%.4f %.4f %.4f %.4f %.4f %.4f %.4f\n", t * 0.5, 90 + sin(t / 3.0), 0, z, x, y, 12.5
        }
    }'
}
for F in 1 2 3 64 333; do
    synth $F > s$F.bvh
    target "s$F.bvh" "synthetic $F frames (wraps, flips, a still channel)" 0.25 -- --max-rot 10
done
target s333.bvh "synthetic 333 frames" 0.25 --block-frames 16 -- --max-rot 10
# the sparse model in front of the transform (MODEL_BLOCKs: SPEC.md 6.8, 6.10)
for f in "$TOP"/corpus/bvh/*.bvh; do
    target "$f" "corpus/bvh/$(basename "$f") with the model" 0.25 --method sisr -- --max-rot 10
done
AT_MOST=1 target s333.bvh "synthetic 333 frames" 0.1 --max-error 0.2 -- --max-rot 0.2

# --- determinism, -l
f=$(ls "$TOP"/corpus/bvh/*.bvh | head -n 1)
"$SISRZ" --mean-error 0.2 -T 1 -c "$f" > t1.sisr 2> "$T/err"
"$SISRZ" --mean-error 0.2 -T 2 --block-frames 64 -c "$f" > t2a.sisr 2>> "$T/err"
"$SISRZ" --mean-error 0.2 -T 1 --block-frames 64 -c "$f" > t2b.sisr 2>> "$T/err"
"$SISRZ" --mean-error 0.2 -T 1 -c "$f" > t3.sisr 2>> "$T/err"
if cmp -s t1.sisr t3.sisr && cmp -s t2a.sisr t2b.sisr; then
    pass "--mean-error is deterministic (twice; -T 1 and -T 2)"
else
    fail "--mean-error is deterministic (twice; -T 1 and -T 2)" "$(cmp t1.sisr t3.sisr; cmp t2a.sisr t2b.sisr)"
fi
run "$UNSISRZ" -l t1.sisr
if rc_is 0 && out_has "mean 0.2 deg"; then pass "-l names the target (mean 0.2 deg)"; else fail "-l names the target" "$(head -c 300 "$T/out")"; fi
run "$SISRZ" -t t1.sisr
check "sisrz -t accepts a transform file" rc_is 0
"$SISRZ" --mean-error 0.25 --max-fk-error 1cm -c "$f" > tfk.sisr 2> "$T/err"
run "$UNSISRZ" -l tfk.sisr
if rc_is 0 && out_has "fk 1 cm" && out_has "mean 0.25 deg"; then pass "-l names both promises of --mean-error 0.25 --max-fk-error 1cm"; else fail "-l names both promises" "$(head -c 300 "$T/out")"; fi

# --- refused
cp "$f" in.bvh
for bad in "--mean-error 0.2 --lossless" "--mean-error 0" \
    "--mean-error -1" "--mean-error 11" "--mean-error abc"; do
    rm -f in.bvh.sisr
    # shellcheck disable=SC2086
    run "$SISRZ" $bad in.bvh
    if rc_is 1 && [ ! -e in.bvh.sisr ] && [ -e in.bvh ] && [ -s "$T/err" ]; then
        pass "refused: sisrz $bad (exit 1, nothing written: $(head -n 1 "$T/err" | cut -c1-100))"
    else
        fail "refused: sisrz $bad" "$(detail); output exists: $([ -e in.bvh.sisr ] && echo yes || echo no)"
    fi
done

# the conflict is found once, before any file is read: neither of two files gets an output
cp in.bvh in2.bvh
rm -f in.bvh.sisr in2.bvh.sisr
run "$SISRZ" --mean-error 0.2 --lossless in.bvh in2.bvh
if rc_is 1 && [ ! -e in.bvh.sisr ] && [ ! -e in2.bvh.sisr ] && [ "$(grep -c 'lossless' "$T/err")" = 1 ]; then
    pass "refused once for two files: sisrz --mean-error 0.2 --lossless a b ($(head -n 1 "$T/err" | cut -c1-100))"
else
    fail "refused once for two files: sisrz --mean-error 0.2 --lossless a b" "$(detail)"
fi

finish
