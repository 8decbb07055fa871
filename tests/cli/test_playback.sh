#!/bin/sh
# test_playback.sh - the playback coding (--playback, flags2 PLAYBACK, SPEC.md 6.12):
#   - the same residuals as the range coder: on the sample clips under every kind of setting
#     (presets, blocks of 16, a world-space bound, a tight bound, a clip with Euler wraps and
#     flips) the decoded text is byte for byte that of the range coder (--no-playback
#     --method predictive), and the bounds
#     hold (bvhcmp, the independent checker); every fourth corpus clip at the default too;
#   - -lv names it; -T 1 and -T 2 write the same bytes; where it does not apply (--lossless,
#     --mean-error) the file is the one without it;
#   - damage past the CRCs: every byte of a playback file's blocks changed (xor 0x55, every
#     fourth also xor 0x01), the section CRCs recomputed: unsisrz -c either says corrupt
#     (exit 1) or writes exactly the undamaged text (a change the format leaves no trace of:
#     an unused context's table made a one-symbol one, a decay whose frequencies come out the
#     same); never anything else, never a signal, never a hang.
# (The plain corruption sweep of test_corrupt.sh has playback files too; players on them are
# in tests/lib/archive/test_player.c.)
. "$(dirname "$0")/lib/common.sh"

fresh playback
B=$SISR_TOP/corpus/bvh
has_playback() { "$SISRZ" -lv "$1" 2>/dev/null | grep -q 'coding: *playback'; }

# a clip whose angles wrap through +-180 and whose spine flips to its twin triple
tiny_bvh tiny.bvh # its skeleton: a hip of 6 channels and a spine of 3
{ sed -n '1,/^MOTION/p' tiny.bvh; printf 'Frames: 60\nFrame Time: 0.0333333\n'; } > wraps.bvh
awk 'function w(x) { x = (x + 180) % 360; if (x < 0) x += 360; return x - 180 }
    BEGIN { for (i = 0; i < 60; i++) { t = i / 30; a = 5 * sin(3 * t); b = 60 * cos(t); c = 179.5 + 2 * sin(4 * t);
        if (i >= 20 && i < 35) { a = a + 180; b = 180 - b; c = c + 180 }
        printf "%.4f %.4f %.4f %.3f %.3f %.3f %.3f %.3f %.3f\n", 3 * sin(t), 90 + sin(2 * t), 0.5 * t,
            w(30 * sin(t + 1)), w(170 * cos(0.7 * t) + 40 * t), w(-20 * t), w(a), w(b), w(c) } }' >> wraps.bvh

# same_as_predictive NAME FILE OPTS...: --playback and the range coder's predictive blocks
# decode alike
same_as_predictive() {
    _name=$1 _f=$2
    shift 2
    "$SISRZ" "$@" --playback -c "$_f" > p.sisr 2> "$T/err" &&
        "$SISRZ" "$@" --no-playback --method predictive -c "$_f" > r.sisr 2>> "$T/err" &&
        "$UNSISRZ" -c p.sisr > p.bvh 2>> "$T/err" && "$UNSISRZ" -c r.sisr > r.bvh 2>> "$T/err"
    rc=$?
    check "$_name $*: decodes (exit 0)" rc_is 0
    check "$_name $*: the range coder's text, byte for byte ($(size_of p.sisr) vs $(size_of r.sisr) bytes)" \
        cmp -s p.bvh r.bvh
    check "$_name $*: -lv says playback" has_playback p.sisr
    check "$_name $* --no-playback: -lv does not" sh -c "! $(command -v "$SISRZ") -lv r.sisr | grep -q 'coding: *playback'"
}

for f in walk run jump walk30_allpos; do
    for opts in "" "-1" "-9" "--block-frames 16" "--max-fk-error 1" "--max-error 0.001"; do
        # shellcheck disable=SC2086
        same_as_predictive $f.bvh "$B/$f.bvh" $opts
    done
done
same_as_predictive wraps.bvh wraps.bvh --block-frames 16
same_as_predictive wraps.bvh wraps.bvh -9

# the bounds, by the independent checker
if [ -n "${BVHCMP:-}" ] && [ -x "$BVHCMP" ]; then
    for e in 0.01 0.1 1; do
        "$SISRZ" --playback --max-error "$e" --max-pos-error 0.05 -c "$B/walk.bvh" > e.sisr 2> "$T/err" &&
            "$UNSISRZ" -c e.sisr > e.bvh 2>> "$T/err"
        rc=$?
        "$BVHCMP" --max-rot "$e" --max-pos 0.05 "$B/walk.bvh" e.bvh > "$T/cmp" 2>&1
        check "--playback --max-error $e: bvhcmp --max-rot $e --max-pos 0.05 holds" sh -c "[ $? = 0 ] && [ $rc = 0 ]"
    done
    "$SISRZ" --playback --max-fk-error 0.5 -c "$B/run.bvh" > fk.sisr 2> "$T/err" &&
        "$UNSISRZ" -c fk.sisr > fk.bvh 2>> "$T/err"
    rc=$?
    "$BVHCMP" --max-fk 0.5 "$B/run.bvh" fk.bvh > "$T/cmp" 2>&1
    check "--playback --max-fk-error 0.5: bvhcmp --max-fk 0.5 holds" sh -c "[ $? = 0 ] && [ $rc = 0 ]"
else
    skip "bounds" "no bvhcmp"
fi

# every real clip at the default: the predictive coder's text
if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -d "$SISR_CORPUS_DIR" ]; then
    n=0 bad=0 k=0
    for f in $(find "$SISR_CORPUS_DIR" -iname '*.bvh' -type f | LC_ALL=C sort); do
        k=$((k + 1))
        [ $((k % 4)) = 1 ] || continue # (test_player.c compares every clip's floats)
        "$SISRZ" --playback -c "$f" 2> "$T/err" | "$UNSISRZ" -c > p.bvh 2>> "$T/err" &&
            "$SISRZ" --no-playback --method predictive -c "$f" 2>> "$T/err" | "$UNSISRZ" -c > r.bvh 2>> "$T/err" &&
            cmp -s p.bvh r.bvh || { bad=$((bad + 1)); echo "differs: $f"; }
        n=$((n + 1))
    done
    check "every fourth corpus clip ($n): --playback decodes to the range coder's text" test "$bad" = 0
else
    skip "corpus clips" "SISR_CORPUS_DIR not set"
fi

# the default since sisr 0.7; --method auto is the predictive coder in it, sisr the model's
# range-coded blocks
"$SISRZ" -c "$B/walk.bvh" > d.sisr 2> "$T/err"
"$SISRZ" --playback -c "$B/walk.bvh" > d2.sisr 2>> "$T/err"
check "the default is --playback (the same bytes)" cmp -s d.sisr d2.sisr
"$SISRZ" --method auto -c "$B/walk.bvh" > d3.sisr 2>> "$T/err"
check "--method auto: the default's bytes" cmp -s d.sisr d3.sisr
"$SISRZ" --method sisr -c "$B/walk.bvh" > s.sisr 2>> "$T/err"
check "--method sisr: range-coded model blocks (no playback coding)" \
    sh -c "! $(command -v "$SISRZ") -lv s.sisr | grep -q 'coding: *playback' && $(command -v "$SISRZ") -lv s.sisr | grep -q '([1-9][0-9]* with the sparse model)'"

# determinism, and where the coding does not apply
"$SISRZ" --playback -T 1 --block-frames 64 -c "$B/walk.bvh" > t1.sisr 2> "$T/err"
"$SISRZ" --playback -T 2 --block-frames 64 -c "$B/walk.bvh" > t2.sisr 2>> "$T/err"
check "--playback: -T 1 and -T 2 write the same bytes" cmp -s t1.sisr t2.sisr
"$SISRZ" --playback --lossless -c "$B/run.bvh" > l1.sisr 2> "$T/err"
"$SISRZ" --lossless -c "$B/run.bvh" > l2.sisr 2>> "$T/err"
check "--playback --lossless: the lossless file (the playback coding is lossy only)" cmp -s l1.sisr l2.sisr
"$SISRZ" --playback --mean-error 0.25 -c "$B/run.bvh" > m1.sisr 2> "$T/err"
"$SISRZ" --mean-error 0.25 -c "$B/run.bvh" > m2.sisr 2>> "$T/err"
check "--playback --mean-error: the transform file (no playback coding with a mean target)" cmp -s m1.sisr m2.sisr

# damage past the CRCs, every byte of every block of two small files
"$SISRZ" --playback --block-frames 16 -c wraps.bvh > w.sisr 2> "$T/err"
"$SISRZ" --playback --max-fk-error 0.5 --block-frames 16 -c wraps.bvh > wfk.sisr 2>> "$T/err"
for f in w wfk; do
    python3 - "$UNSISRZ" $f.sisr > "$T/sweep" 2>&1 <<'PY'
import struct, subprocess, sys, zlib
unsisrz, path = sys.argv[1], sys.argv[2]
data = open(path, 'rb').read()
good = subprocess.run([unsisrz, '-c', path], capture_output=True).stdout
def crc(b): return zlib.crc32(bytes(b)) & 0xFFFFFFFF
def fix(b):
    struct.pack_into('<I', b, 12, crc(b[0:12]))
    p = 16
    while p + 16 <= len(b):
        struct.pack_into('<I', b, p + 8, crc(b[p:p + 8]))
        n = struct.unpack_from('<I', b, p + 4)[0]
        struct.pack_into('<I', b, p + 12 + n, crc(b[p + 12:p + 12 + n]))
        p += 16 + n
    return b
blocks, p = [], 16
while p + 16 <= len(data):
    n = struct.unpack_from('<I', data, p + 4)[0]
    if data[p] == 2:
        blocks.append((p + 12, p + 12 + n))
    p += 16 + n
tried = same = bad = 0
for lo, hi in blocks:
    for q in range(lo, hi):
        for x in (0x55, 0x01) if q % 4 == 0 else (0x55,):
            b = bytearray(data); b[q] ^= x
            r = subprocess.run([unsisrz, '-c', '-'], input=bytes(fix(b)), capture_output=True, timeout=20)
            tried += 1
            if r.returncode == 0 and r.stdout == good:
                same += 1
            elif r.returncode == 1 and b'corrupt' in r.stderr:
                pass  # (-c to a pipe: what came before the damaged block is out already)
            else:
                bad += 1
                print('byte %d ^ 0x%02x: exit %d, %d bytes out, %s' % (q, x, r.returncode, len(r.stdout),
                      r.stderr.decode(errors='replace').strip()[:120]))
print('tried %d same %d bad %d' % (tried, same, bad))
PY
    res=$(tail -n 1 "$T/sweep")
    check "$f.sisr ($(size_of $f.sisr) bytes): every block byte changed past the CRCs: corrupt, or the same text ($res)" \
        sh -c "echo '$res' | grep -q 'bad 0\$'"
    grep -v '^tried' "$T/sweep" | head -5
done

finish
