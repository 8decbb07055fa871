#!/bin/sh
# test_codec.sh - what the options ask of the codec, checked from outside: levels, error
# bounds (with the independent checker $BVHCMP), lossless byte-exactness, --frames, -l.
. "$(dirname "$0")/lib/common.sh"

have_bvhcmp() { [ -n "${BVHCMP:-}" ] && [ -x "$BVHCMP" ]; }

fresh codec
gen_bvh clip.bvh 1200
nframes=1200

# --- lossless: byte for byte
run "$SISRZ" --lossless clip.bvh
check "--lossless: exit 0" rc_is 0
mv clip.bvh clip.orig
run "$UNSISRZ" clip.sisr
check "--lossless round trip is byte-exact (cmp)" cmp -s clip.bvh clip.orig
mv clip.orig clip.bvh
rm -f clip.sisr
printf 'HIERARCHY\r\nROOT  Hips\r\n{\r\n  OFFSET 0 0 0\r\n  CHANNELS 3 Zrotation Xrotation Yrotation\r\n  End Site\r\n  {\r\n    OFFSET 0 1 0\r\n  }\r\n}\r\nMOTION\r\nFrames: 2\r\nFrame Time: .04\r\n1.50  -0 3e1\r\n\t4 5.000 6\r\n' > odd.bvh
"$SISRZ" --lossless -c odd.bvh 2>"$T/err" | "$UNSISRZ" -c > odd.out 2>>"$T/err"
check "--lossless keeps CRLF, odd spacing and number spellings" cmp -s odd.bvh odd.out

# --- levels
for l in 1 9; do
    "$SISRZ" -$l -c clip.bvh > l$l.sisr 2>"$T/err"
done
s1=$(size_of l1.sisr); s9=$(size_of l9.sisr)
check "-1 and -9 give different sizes ($s1, $s9)" test "$s1" != "$s9"
"$SISRZ" --fast -c clip.bvh > fast.sisr 2>/dev/null
"$SISRZ" --best -c clip.bvh > best.sisr 2>/dev/null
check "--fast = -1" cmp -s fast.sisr l1.sisr
check "--best = -9" cmp -s best.sisr l9.sisr
"$SISRZ" -c clip.bvh > d1.sisr 2>/dev/null
"$SISRZ" -c clip.bvh > d2.sisr 2>/dev/null
check "compression is deterministic" cmp -s d1.sisr d2.sisr

# --- error bounds, checked by the independent checker
if have_bvhcmp; then
    for e in 0.01 0.1 1; do
        "$SISRZ" --max-error "$e" --max-pos-error 0.05 -c clip.bvh > e.sisr 2>"$T/err"
        "$UNSISRZ" -c e.sisr > e.bvh 2>>"$T/err"
        rc=$?
        "$BVHCMP" --max-rot "$e" --max-pos 0.05 clip.bvh e.bvh > "$T/cmp" 2>&1
        check "--max-error $e: bvhcmp --max-rot $e --max-pos 0.05 holds" sh -c "[ $? = 0 ] && [ $rc = 0 ]"
    done
    "$SISRZ" -c clip.bvh > def.sisr 2>/dev/null && "$UNSISRZ" -c def.sisr > def.bvh 2>/dev/null
    run "$SISRZ" -lv def.sisr
    rot=$(awk '/bounds:/ && /rotation/ { print $3 }' "$T/out")
    pos=$(awk '/bounds:/ && /rotation/ { print $6 }' "$T/out")
    if [ -n "$rot" ] && [ -n "$pos" ]; then
        "$BVHCMP" --max-rot "$rot" --max-pos "$pos" clip.bvh def.bvh > "$T/cmp" 2>&1
        check "default level: the bounds -lv reports ($rot deg, $pos units) hold" test $? = 0
    else
        fail "default level bounds" "-lv printed no 'bounds: rotation E deg, position P units' line"
    fi
else
    skip "error bounds" "BVHCMP not set"
fi
"$SISRZ" --max-error 0.5 -c clip.bvh > m.sisr 2>/dev/null
"$UNSISRZ" -c m.sisr > m.bvh 2>/dev/null
check "lossy output keeps the frame count" test "$(motion_lines m.bvh)" = "$nframes"

# --- --frames A:B
"$SISRZ" --block-frames 64 -c clip.bvh > f.sisr 2>/dev/null
run "$UNSISRZ" --frames 100:350 -c f.sisr
cp "$T/out" part.bvh
check "--frames 100:350: exit 0" rc_is 0
check "--frames 100:350 gives 250 frame lines" test "$(motion_lines part.bvh)" = 250
check "--frames 100:350: 'Frames: 250'" test "$(frames_header part.bvh)" = 250
run "$UNSISRZ" --frames 1000: -c f.sisr
cp "$T/out" tail.bvh
check "--frames 1000: gives the last 200 frames" test "$(motion_lines tail.bvh)" = 200
if have_bvhcmp; then
    "$UNSISRZ" -c f.sisr > full.bvh 2>/dev/null
    awk 'seen { n++; if (n > 100 && n <= 350) print; next } { print } /^[ \t]*Frame Time:/ { seen = 1 }' full.bvh |
        sed 's/^Frames: .*/Frames: 250/' > expect.bvh
    "$BVHCMP" --max-rot 0.000001 --max-pos 0.000001 expect.bvh part.bvh > "$T/cmp" 2>&1
    check "--frames 100:350 are the same frames as a full decode" test $? = 0
fi
cp f.sisr g.sisr
run "$UNSISRZ" --frames 10:20 g.sisr
check "--frames to a file: exit 0" rc_is 0
check "--frames to a file: 10 frames" test "$(motion_lines g.bvh 2>/dev/null)" = 10

# --- -l
"$SISRZ" --lossless -c clip.bvh > ll.sisr 2>/dev/null
run "$SISRZ" -l ll.sisr
check "-l: exit 0" rc_is 0
check "-l: header names the columns" sh -c "head -n 1 '$T/out' | grep -q frames && head -n 1 '$T/out' | grep -q ratio"
line=$(sed -n 2p "$T/out")
set -- $line
check "-l: frames column = $nframes" test "${1:-}" = "$nframes"
check "-l: joints column = 5" test "${2:-}" = 5
check "-l: channels column = 18" test "${3:-}" = 18
check "-l: fps column = 120.00" test "${4:-}" = 120.00
check "-l: duration column = 10.00" test "${5:-}" = 10.00
check "-l: original size column = input size" test "${6:-}" = "$(size_of clip.bvh)"
check "-l: decoded size column = the size of what unsisrz writes" test "${7:-}" = "$("$UNSISRZ" -c ll.sisr | wc -c | tr -d ' ')"
check "-l: compressed size column = file size" test "${8:-}" = "$(size_of ll.sisr)"
check "-l: ratio column N.NN:1" sh -c "echo '${9:-}' | grep -qE '^[0-9]+\.[0-9]{2}:1$'"
check "-l: mode lossless" sh -c "echo '$line' | grep -q lossless"
check "-l: name column" sh -c "echo '$line' | grep -q 'll.sisr\$'"
run "$SISRZ" -l m.sisr ll.sisr
check "-l lossy: mode 'max 0.5 deg, ... units'" out_has "max 0.5 deg, "
check "-l two files: total line" sh -c "[ \$(wc -l < '$T/out') = 4 ] && tail -n 1 '$T/out' | grep -q total"
run "$SISRZ" -lv ll.sisr
check "-lv: frame time text" out_has "0.0083333"
check "-lv: checksum" sh -c "grep -i checksum '$T/out' | grep -qE '[0-9a-f]{8}'"
check "-lv: blocks" out_has "blocks"
run "$UNSISRZ" -l clip.bvh
check "-l on a non-.sisr file: exit 1" rc_is 1

# --- the project's sample clips and real clips: lossless exact, default within its bounds
roundtrip_clip() { # FILE LABEL
    "$SISRZ" --lossless -c "$1" > rt.sisr 2>"$T/err" && "$UNSISRZ" -c rt.sisr > rt.bvh 2>>"$T/err"
    rc=$?
    check "$2: lossless round trip cmp" cmp -s "$1" rt.bvh
    if have_bvhcmp; then
        "$SISRZ" -c "$1" > rt.sisr 2>"$T/err" && "$UNSISRZ" -c rt.sisr > rt.bvh 2>>"$T/err"
        rc=$?
        "$SISRZ" -lv rt.sisr > "$T/lv" 2>/dev/null
        r=$(awk '/bounds:/ && /rotation/ { print $3 }' "$T/lv")
        p=$(awk '/bounds:/ && /rotation/ { print $6 }' "$T/lv")
        "$BVHCMP" --max-rot "${r:-0}" --max-pos "${p:-0}" "$1" rt.bvh > "$T/cmp" 2>&1
        check "$2: default level within its bounds" sh -c "[ $? = 0 ] && [ $rc = 0 ]"
    fi
}
n=0
for f in "$TOP"/corpus/bvh/*.bvh; do
    [ -e "$f" ] || continue
    roundtrip_clip "$f" "corpus/bvh/$(basename "$f")"
    n=$((n + 1))
done
[ $n = 0 ] && skip "corpus/bvh clips" "corpus/bvh/*.bvh not found"
if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -d "$SISR_CORPUS_DIR" ]; then
    find "$SISR_CORPUS_DIR" -iname '*.bvh' -type f | sort | head -n 3 > "$T/real"
    while read -r f; do
        roundtrip_clip "$f" "real clip $(basename "$f")"
    done < "$T/real"
    [ -s "$T/real" ] || skip "real clips" "no *.bvh under SISR_CORPUS_DIR"
else
    skip "real clips" "SISR_CORPUS_DIR not set"
fi

finish
