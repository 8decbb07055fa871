#!/bin/sh
# test_zeros.sh - lossless files whose values are padded with zeros past the decimals they
# hold ("0.292900": 4 decimals written with 6), flag ZEROS (SPEC.md 5.1, 6.7): byte-exact
# round trips, the flag set exactly where it pays, and the padding costing (almost) nothing.
. "$(dirname "$0")/lib/common.sh"

fresh zeros
B=$SISR_TOP/corpus/bvh

# pad FILE OUT K: every motion value with a point gets K more zeros ("1.2345" -> "1.234500")
pad() {
    awk -v k="$3" 'm { out = ""; for (i = 1; i <= NF; i++) { v = $i;
            if (index(v, ".")) for (j = 0; j < k; j++) v = v "0";
            out = out (i > 1 ? " " : "") v } print out; next }
        { print } /^Frame Time/ { m = 1 }' "$1" > "$2"
}
zeros_flag() { "$SISRZ" -lv "$1" 2>/dev/null | grep -q 'padded decimals coded as held'; }

# --- the sample clips, padded by 2 and by 3 zeros: exact, flagged, and about the size of
# the unpadded clip's file (without the flag each value would cost 6.6 or 10 bits more)
for f in walk run jump walk30_allpos; do
    for k in 2 3; do
        pad "$B/$f.bvh" $f-$k.bvh $k
        "$SISRZ" --lossless -c $f-$k.bvh > $f-$k.sisr 2> "$T/err" &&
            "$UNSISRZ" -c $f-$k.sisr > $f-$k.out 2>> "$T/err"
        check "$f.bvh padded by $k zeros: lossless round trip cmp" cmp -s $f-$k.bvh $f-$k.out
        check "$f.bvh padded by $k zeros: -lv shows the flag" zeros_flag $f-$k.sisr
        "$SISRZ" --lossless -c "$B/$f.bvh" > $f.sisr 2> "$T/err"
        s0=$(size_of $f.sisr); sk=$(size_of $f-$k.sisr)
        check "$f.bvh padded by $k zeros: $sk bytes, at most 2 % + 64 above the unpadded $s0" \
            test "$sk" -le $((s0 + s0 / 50 + 64))
    done
    check "$f.bvh as it is: no flag (nothing padded)" sh -c "! $(command -v "$SISRZ") -lv $f.sisr | grep -q 'padded decimals'"
done

# --- every channel's zeros per block: padded in the first block, not in the second (blocks
# of 16 frames), scientific notation, negative zeros, Euler wraps (the branch offset
# 180 a 10^-x is a multiple of 10^z), a zero channel, and tokens stored verbatim
cat > edge.bvh <<'BVH'
HIERARCHY
ROOT Hips
{
	OFFSET 0.000000 90.000000 0.000000
	CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
	JOINT Spine
	{
		OFFSET 0.000000 10.000000 0.000000
		CHANNELS 3 Zrotation Xrotation Yrotation
		End Site
		{
			OFFSET 0.000000 10.000000 0.000000
		}
	}
}
MOTION
Frames: 40
Frame Time: 0.0083333
BVH
awk 'BEGIN { for (i = 0; i < 40; i++) {
    a = sprintf("%.6f", 3 * sin(i / 7)); if (i < 16) a = sprintf("%.4f00", 3 * sin(i / 7));
    b = sprintf("%.6e", 1500 + 20 * i); c = (i % 5 == 0) ? "-0.000000" : sprintf("%.3f000", i / 9);
    w = sprintf("%.2f0000", 179.3 + 0.1 * i); if (w + 0 > 180) w = sprintf("%.2f0000", w - 360);
    v = (i % 9 == 4) ? "0012.50" : sprintf("%.1f00000", 10 + i / 3);
    printf "%s %s %s %s 0.000000 %s %.6f 1.5E+01 %s00\n", a, b, c, w, v, sin(i), 2 * i }}' >> edge.bvh
"$SISRZ" --lossless --block-frames 16 -c edge.bvh > edge.sisr 2> "$T/err" &&
    "$UNSISRZ" -c edge.sisr > edge.out 2>> "$T/err"
check "mixed padding, scientific, -0, wraps, verbatim (blocks of 16): lossless cmp" cmp -s edge.bvh edge.out
check "... with the flag" zeros_flag edge.sisr
for j in 1 2; do
    "$SISRZ" --lossless --block-frames 16 -T $j -c edge.bvh > edge-T$j.sisr 2> "$T/err"
done
check "... the same bytes with 1 and 2 threads" cmp -s edge-T1.sisr edge-T2.sisr
check "... and as without -T" cmp -s edge-T1.sisr edge.sisr

# --- archives: a padded clip and a plain one, each clip with its own flags
mkdir arc && cp walk-2.bvh "$B/run.bvh" arc/
(cd arc && "$SISRZ" -q --lossless -o ../a.sisr walk-2.bvh run.bvh) 2> "$T/err"
for n in walk-2.bvh run.bvh; do
    "$UNSISRZ" -c --clip $n a.sisr > arc-$n 2>> "$T/err"
    check "archive: clip $n lossless cmp" cmp -s arc/$n arc-$n
done

# --- real clips padded the same way, when the corpus is there
if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -d "$SISR_CORPUS_DIR/cmu_mb" ]; then
    for f in "$SISR_CORPUS_DIR"/cmu_mb/*.bvh; do
        n=$(basename "$f" .bvh)
        pad "$f" real.bvh 2
        "$SISRZ" --lossless -c real.bvh > real.sisr 2> "$T/err" &&
            "$UNSISRZ" -c real.sisr > real.out 2>> "$T/err"
        check "cmu_mb/$n padded by 2 zeros: lossless round trip cmp" cmp -s real.bvh real.out
        "$SISRZ" --lossless -c "$f" > real0.sisr 2> "$T/err"
        s0=$(size_of real0.sisr); sk=$(size_of real.sisr)
        check "cmu_mb/$n padded: $sk bytes, within 1 % of the unpadded $s0" \
            test "$sk" -le $((s0 + s0 / 100))
    done
else
    skip "real clips padded" "no corpus (SISR_CORPUS_DIR)"
fi
finish
