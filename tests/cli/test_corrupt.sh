#!/bin/sh
# test_corrupt.sh - damaged .sisr files are always rejected, cleanly.
#
# Four small files of one inline clip (40 frames, 9 channels, --block-frames 16, so 3 blocks
# and a block index): lossy, lossy with the sparse model in every block (MODEL_BLOCK
# sections), lossless (also with its values padded by two zeros: flag ZEROS), the transform
# coding (with and without a world-space bound), the playback coding (with and without
# one), and lossy through pipes (stdin and stdout: the
# encoder cannot seek back, so the frame count in the CLIP section is not patched).  For every byte position p of each:
#   - flip: byte p xor 0x55;  trunc: only the first p bytes (p = 0..size-1);
#   - `unsisrz -c damaged > out` must exit 1 (not 0, not a signal, not a 10 s hang) and say
#     "corrupt", "truncated", "unsupported" or "not in .sisr format" on stderr (truncations:
#     "truncated", "not in .sisr format" or "corrupt");
#   - for every 8th position also `unsisrz damaged.sisr` (to a file): the same, and no output
#     file (nor temporary) left in its directory.
# Files over 3000 bytes would get every byte of the first 2000 and then every 7th (none of
# these is that large).  The loop runs in tests/tools/flipbyte.c (compiled here), 2 runs at
# a time, because a shell loop would spend most of its time starting processes.
. "$(dirname "$0")/lib/common.sh"

fresh corrupt
: "${SISR_CC:=cc}"
FLIP=$T/flipbyte
if ! $SISR_CC -std=c11 -O2 -o "$FLIP" "$TOP/tests/tools/flipbyte.c" 2> "$T/err"; then
    fail "compile tests/tools/flipbyte.c" "$(tr '\n' '|' < "$T/err" | cut -c1-300)"
    finish
fi

# The clip: a hip with 6 channels, a spine with 3, wide angles (near +-180) among them.
{
    cat <<'BVH'
HIERARCHY
ROOT Hips
{
	OFFSET 0.00 0.00 0.00
	CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
	JOINT Spine
	{
		OFFSET 0.00 5.00 0.00
		CHANNELS 3 Zrotation Xrotation Yrotation
		End Site
		{
			OFFSET 0.00 5.00 0.00
		}
	}
}
MOTION
Frames: 40
Frame Time: 0.0333333
BVH
    awk 'BEGIN { for (i = 0; i < 40; i++) { t = i / 30;
        printf "%.4f %.4f %.4f %.3f %.3f %.3f %.3f %.3f %.3f\n", 3 * sin(t), 90 + sin(2 * t),
            0.5 * t, 30 * sin(t + 1), 170 * cos(0.7 * t), -20 * t, 5 * sin(3 * t),
            60 * cos(t), 179.5 + 2 * sin(4 * t) } }'
} > clip.bvh

"$SISRZ" --block-frames 16 -c clip.bvh > lossy.sisr 2> "$T/err" &&
    "$SISRZ" --block-frames 16 --method sisr -c clip.bvh > model.sisr 2>> "$T/err" &&
    "$SISRZ" --block-frames 16 --lossless -c clip.bvh > lossless.sisr 2>> "$T/err" &&
    cat clip.bvh | "$SISRZ" --block-frames 16 2>> "$T/err" | cat > pipe.sisr &&
    "$SISRZ" --mean-error 0.2 --max-error 1 -c clip.bvh > transform.sisr 2>> "$T/err" &&
    "$SISRZ" --mean-error 0.2 --max-fk-error 0.5 --block-frames 16 -c clip.bvh > transform-fk.sisr 2>> "$T/err" &&
    awk 'm { for (i = 1; i <= NF; i++) $i = $i "00" } { print } /^Frame Time/ { m = 1 }' clip.bvh > padded.bvh &&
    "$SISRZ" --block-frames 16 --lossless -c padded.bvh > zeros.sisr 2>> "$T/err" &&
    "$SISRZ" --block-frames 16 --playback -c clip.bvh > playback.sisr 2>> "$T/err" &&
    "$SISRZ" --block-frames 16 --playback --max-fk-error 0.5 -c clip.bvh > playback-fk.sisr 2>> "$T/err"
rc=$?
check "make lossy.sisr, model.sisr, lossless.sisr, pipe.sisr, transform.sisr, transform-fk.sisr, zeros.sisr, playback.sisr, playback-fk.sisr" rc_is 0
decodes_40() { rc_is 0 && [ "$(motion_lines "$T/out")" = 40 ]; }
for f in lossy model lossless pipe transform transform-fk zeros playback playback-fk; do
    run "$UNSISRZ" -c $f.sisr
    check "$f.sisr undamaged decodes (exit 0, 40 frames)" decodes_40
done
run "$UNSISRZ" -c zeros.sisr
check "zeros.sisr (values padded by 2 zeros, flag ZEROS) undamaged is byte-exact" cmp -s "$T/out" padded.bvh
run "$UNSISRZ" -c lossless.sisr
check "lossless.sisr undamaged is byte-exact" cmp -s "$T/out" clip.bvh

nfail=0 # FAIL lines printed for single positions (at most 20)
# sweep MODE FILE LABEL
sweep() {
    _file=$2 _label=$3
    _size=$(size_of "$2")
    _dense=
    _note=
    if [ -n "${SISR_SANITIZED:-}" ]; then
        # make asan/ubsan: every 4th position (a sanitized process starts 5 times slower);
        # the plain test suite covers every byte
        _dense="0 4"
        _note=" (every 4th byte, sanitizer build)"
    elif [ "$_size" -gt 3000 ]; then
        _dense="2000 7"
        _note=" (every byte of the first 2000, then every 7th)"
    else
        _dense="$_size 1"
    fi
    rm -rf "$T/sw" && mkdir "$T/sw"
    # shellcheck disable=SC2086
    "$FLIP" sweep "$1" "$2" "$T/sw" "$UNSISRZ" $_dense 8 2 > "$T/sweep" 2> "$T/err"
    _rc=$?
    # shellcheck disable=SC2046
    set -- $(head -n 1 "$T/sweep")
    # now: tried N tofile M bad K
    if [ $_rc != 0 ] || [ "${1:-}" != tried ] || [ $# != 6 ]; then
        fail "$_label of $_file" "flipbyte sweep failed (rc=$_rc): $(tr '\n' '|' < "$T/err" | cut -c1-300)"
        return
    fi
    if [ "$6" = 0 ]; then
        pass "$_label of $_file ($_size bytes): $2 tried$_note, $4 of them also to a file, all rejected"
        return
    fi
    fail "$_label of $_file ($_size bytes)" \
        "$6 of $(($2 + $4)) runs not rejected properly ($2 damaged files$_note, $4 also decoded to a file)"
    tail -n +2 "$T/sweep" | while read -r line; do
        if [ $nfail -lt 20 ]; then echo "FAIL $_label of $_file: $line"; fi
        nfail=$((nfail + 1))
    done
    nfail=$((nfail + $6))
}

"$SISRZ" -lv model.sisr > "$T/l" 2>&1
check "model.sisr is coded with the sparse model" grep -q '(3 with the sparse model)' "$T/l"
for f in lossy.sisr model.sisr lossless.sisr pipe.sisr transform.sisr transform-fk.sisr zeros.sisr playback.sisr playback-fk.sisr; do
    sweep flip "$f" "byte flips"
    sweep trunc "$f" "truncations"
done

finish
