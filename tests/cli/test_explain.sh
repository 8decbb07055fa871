#!/bin/sh
# test_explain.sh - sisrz --explain=DIR FILE.bvh...: the dictionary and each clip's model as
# CSV and SVG (programs/analyze/explain.c):
#   - the files are created, with the documented CSV headers; the dictionary has N x L
#     samples; activations.csv has rows with sane fields; the segments tile the clip;
#   - every SVG is well-formed XML (xmllint when installed, and always a tag-balance check in
#     awk, so that a fresh system without libxml2-utils still checks something);
#   - one summary line per clip on stderr, none with -q;
#   - a bad BVH: exit 1, the reader's file:line:col, no outputs (not even DIR), no temporary;
#     with a good clip before it, the good clip's outputs only;
#   - deterministic: two runs give the same bytes; a second run over the same DIR works;
#   - DIR being a regular file is an error that leaves the file alone; two inputs with the
#     same base name are refused; a clip longer than a block is explained block by block;
#   - -D: the dictionary written is the one given.
. "$(dirname "$0")/lib/common.sh"

walk=$TOP/corpus/bvh/walk.bvh run_=$TOP/corpus/bvh/run.bvh
if [ ! -f "$walk" ] || [ ! -f "$run_" ]; then
    skip "--explain" "corpus/bvh/walk.bvh and run.bvh not found (make corpus)"
    finish
fi
oneline() { tr '\n' '|' < "$1" | cut -c1-300; }

# svg_balanced FILE: the tags of FILE nest properly and the document element is <svg>.
svg_balanced() {
    awk 'BEGIN { RS = "<"; depth = 0; root = ""; bad = "" }
    NR == 1 { next }                                   # text before the first tag
    {
        i = index($0, ">")
        if (i == 0) { bad = "unterminated tag"; exit }
        tag = substr($0, 1, i - 1)
        if (tag ~ /^[?!]/) next                        # <?xml ...?>, comments, doctype
        if (tag ~ /^\//) {
            name = substr(tag, 2); sub(/[ \t\r\n].*/, "", name)
            if (depth == 0 || stack[depth] != name) { bad = "</" name "> does not match"; exit }
            depth--
            next
        }
        name = tag; sub(/[ \t\r\n\/].*/, "", name)
        if (name == "") { bad = "empty tag"; exit }
        if (root == "") root = name
        else if (depth == 0) { bad = "content after the document element"; exit }
        if (tag !~ /\/$/) stack[++depth] = name
    }
    END {
        if (bad == "" && depth != 0) bad = depth " unclosed element(s)"
        if (bad == "" && root != "svg") bad = "document element is <" root ">"
        if (bad != "") { print FILENAME ": " bad > "/dev/stderr"; exit 1 }
    }' "$1"
}

# svg_ok FILE: well-formed (xmllint if present) and balanced.
svg_ok() {
    if have xmllint; then
        xmllint --noout "$1" 2> "$T/err" || return 1
    fi
    svg_balanced "$1" 2> "$T/err"
}

fresh explain
cp "$walk" walk.bvh
cp "$run_" run.bvh
frames_walk=$(motion_lines walk.bvh)
frames_run=$(motion_lines run.bvh)
mkdir sub0

# --- the files
run "$SISRZ" --explain=out walk.bvh run.bvh
check "explain: exit 0" rc_is 0
cp "$T/err" summary.txt
missing=
for f in dictionary.csv dictionary.svg walk.segments.csv walk.activations.csv walk.svg \
    run.segments.csv run.activations.csv run.svg; do
    [ -s "out/$f" ] || missing="$missing $f"
done
if [ -z "$missing" ]; then pass "explain: DIR created with the dictionary's and both clips' files"
else fail "explain: files" "missing:$missing; $(detail)"; fi
check "explain: no temporary left in DIR" no_temps out
check "explain: nothing written beside DIR" test ! -e walk.bvh.sisr -a ! -e walk.sisr

# --- CSV headers and contents
check "dictionary.csv header" test "$(head -n 1 out/dictionary.csv)" = "basis,sample,value"
check "segments.csv header" test "$(head -n 1 out/walk.segments.csv)" = \
    "segment,start_frame,end_frame,frames,samples"
check "activations.csv header" test "$(head -n 1 out/walk.activations.csv)" = \
    "joint,channel,time_line,time_frame,basis,weight"

# the dictionary: N bases x L samples, every (basis, sample) once, basis-major
if awk -F, 'NR > 1 { b[NR - 2] = $1; t[NR - 2] = $2; n++; if ($1 > nb) nb = $1; if ($2 > ns) ns = $2 }
            END { if (n == 0 || n != (nb + 1) * (ns + 1)) exit 1
                  for (k = 0; k < n; k++) if (b[k] != int(k / (ns + 1)) || t[k] != k % (ns + 1)) exit 1 }' \
        out/dictionary.csv; then
    pass "dictionary.csv: N x L samples, basis-major ($(($(wc -l < out/dictionary.csv) - 1)) rows)"
else
    fail "dictionary.csv: N x L samples" "$(head -n 3 out/dictionary.csv | tr '\n' '|')"
fi
nbasis=$(awk -F, 'NR > 1 && $1 + 1 > n { n = $1 + 1 } END { print n + 0 }' out/dictionary.csv)

rows=$(($(wc -l < out/walk.activations.csv) - 1))
if [ "$rows" -gt 0 ]; then pass "walk.activations.csv: $rows rows"
else fail "walk.activations.csv has rows" "$(oneline out/walk.activations.csv)"; fi
# fields: joint, *rotation, integer line time, frame time inside the clip (give or take the
# length of a basis, which may overhang either end), basis id of the dictionary, weight > 0
bad=$(awk -F, -v nb="$nbasis" -v n="$frames_walk" '
    NR > 1 && (NF != 6 || $1 == "" || $2 !~ /^[XYZ]rotation$/ || $3 != int($3) ||
               $4 + 0 < -n || $4 + 0 > n || $5 != int($5) || $5 < 0 || $5 >= nb ||
               !($6 + 0 > 0)) { print NR ": " $0; exit }' out/walk.activations.csv)
if [ -z "$bad" ]; then pass "walk.activations.csv: every row well-formed"
else fail "walk.activations.csv rows" "$bad"; fi
check "run.activations.csv has rows" test "$(wc -l < out/run.activations.csv)" -gt 1

# the segments tile [0, frames): consecutive, frames = end - start, samples >= 1
for c in walk run; do
    eval "nf=\$frames_$c"
    bad=$(awk -F, -v n="$nf" '
        NR == 1 { next }
        { if ($1 != NR - 2 || $2 != end || $4 != $3 - $2 || $4 < 1 || $5 < 1) { print NR ": " $0; exit }
          end = $3 }
        END { if (end != n) print "last end_frame " end " != " n " frames" }' "out/$c.segments.csv")
    if [ -z "$bad" ]; then pass "$c.segments.csv: $(($(wc -l < "out/$c.segments.csv") - 1)) segments tile the $nf frames"
    else fail "$c.segments.csv tiles the clip" "$bad"; fi
done

# --- SVG
for f in out/dictionary.svg out/walk.svg out/run.svg; do
    check "$(basename "$f"): well-formed XML$(have xmllint && echo ' (xmllint)')" svg_ok "$f"
done
check "walk.svg: axes labelled with units" sh -c "grep -q 'angle (deg)' out/walk.svg && grep -q '>frame' out/walk.svg"
check "walk.svg: the original, the model and the activations" \
    sh -c "grep -q 'original (mean removed)' out/walk.svg && grep -q '>model<' out/walk.svg && grep -q 'activation' out/walk.svg"
check "dictionary.svg: one plot per basis" test "$(grep -c '>basis [0-9]*<' out/dictionary.svg)" = "$nbasis"

# --- summary lines
if grep -qE "^[^:]*: walk: $frames_walk frames, [0-9]+ segments?, [0-9]+ activations? on [0-9]+ of [0-9]+ joints, model fit RMS [0-9.]+ deg .*-> out/walk\.svg$" summary.txt &&
    grep -qE ": run: $frames_run frames, .*-> out/run\.svg$" summary.txt &&
    [ "$(wc -l < summary.txt)" -eq 2 ]; then
    pass "summary: one line per clip on stderr"
else
    fail "summary lines" "$(oneline summary.txt)"
fi
run "$SISRZ" -q --explain=outq walk.bvh
if [ $rc = 0 ] && [ ! -s "$T/err" ] && [ -s outq/walk.svg ]; then pass "-q: no summary line"
else fail "-q: silent" "$(detail)"; fi

# --- determinism, and a second run over the same DIR
run "$SISRZ" -q --explain=out2 walk.bvh run.bvh
diffs=
for f in out/*; do cmp -s "$f" "out2/$(basename "$f")" || diffs="$diffs $(basename "$f")"; done
if [ $rc = 0 ] && [ -z "$diffs" ]; then pass "deterministic: two runs give the same bytes"
else fail "deterministic" "rc $rc, differ:$diffs"; fi
run "$SISRZ" -q --explain=out walk.bvh
if [ $rc = 0 ] && cmp -s out/walk.svg out2/walk.svg && no_temps out; then
    pass "a second run over the same DIR replaces the files"
else
    fail "second run over DIR" "$(detail)"
fi
( cd sub0 && "$SISRZ" -q --explain=../out3 ../walk.bvh 2> "$T/err" )
if cmp -s out2/walk.activations.csv out3/walk.activations.csv && cmp -s out2/walk.svg out3/walk.svg; then
    pass "same bytes when run from another directory"
else
    fail "same bytes when run from another directory" "$(oneline "$T/err")"
fi

# --- errors
printf 'HIERARCHY\nROOT a\n{\n' > bad.bvh
run "$SISRZ" --explain=bad_out bad.bvh
if [ $rc = 1 ] && grep -q 'bad.bvh:[0-9]*:[0-9]*:' "$T/err" && [ ! -e bad_out ]; then
    pass "bad BVH: exit 1, file:line:col, no outputs (DIR not created)"
else
    fail "bad BVH" "$(detail); $(ls bad_out 2>&1 | tr '\n' ' ')"
fi
# a value that is not a number, after a good header
sed '/^Frame Time:/{n;s/^[^ ]*/1x2/;}' walk.bvh > badval.bvh
run "$SISRZ" --explain=out badval.bvh
if [ $rc = 1 ] && grep -q 'badval.bvh:[0-9]*:[0-9]*:' "$T/err" && [ ! -e out/badval.svg ] &&
    [ ! -e out/badval.segments.csv ] && [ ! -e out/badval.activations.csv ] && no_temps out; then
    pass "bad value in the motion: exit 1, file:line:col, no outputs for it"
else
    fail "bad value" "$(detail)"
fi
run "$SISRZ" -q --explain=mixed walk.bvh bad.bvh
if [ $rc = 1 ] && [ -s mixed/walk.svg ] && [ ! -e mixed/bad.svg ] && [ ! -e mixed/bad.segments.csv ]; then
    pass "a good and a bad clip: exit 1, the good clip's outputs only"
else
    fail "good and bad clip" "$(detail)"
fi
run "$SISRZ" --explain=out2 "$T/no-such.bvh"
check "a missing input: exit 1" rc_is 1

printf 'keep me\n' > plain
run "$SISRZ" --explain=plain walk.bvh
if [ $rc = 1 ] && err_has "not a directory" && [ "$(cat plain)" = "keep me" ]; then
    pass "DIR is a regular file: exit 1, the file untouched"
else
    fail "DIR is a regular file" "$(detail)"
fi
run "$SISRZ" --explain=no/such/dir walk.bvh
if [ $rc = 1 ] && [ ! -e no ]; then pass "DIR's parent missing: exit 1 (one level only, as mkdir)"
else fail "DIR's parent missing" "$(detail)"; fi

mkdir -p sub
cp walk.bvh sub/walk.bvh
run "$SISRZ" -q --explain=dup walk.bvh sub/walk.bvh
if [ $rc = 1 ] && grep -q 'sub/walk.bvh' "$T/err" && cmp -s dup/walk.svg out2/walk.svg; then
    pass "two inputs with one base name: the second is refused, the first kept"
else
    fail "same base name" "$(detail)"
fi

# --- a clip longer than a block (4096 frames): explained block by block
gen_bvh long.bvh 5000
run "$SISRZ" --explain=long_out long.bvh
last=$(tail -n 1 long_out/long.segments.csv 2> /dev/null | cut -d, -f3)
if [ $rc = 0 ] && [ "$last" = 5000 ] && grep -q 'long: 5000 frames in 2 blocks' "$T/err" &&
    awk -F, '$2 == 4096 { f = 1 } END { exit !f }' long_out/long.segments.csv; then
    pass "5000 frames: two blocks, the segments cover every frame, one starts at 4096"
else
    fail "long clip" "last end_frame $last; $(detail)"
fi
check "long.svg: well-formed" svg_ok long_out/long.svg

# --- a tiny clip (too short for the model) still gets its files
tiny_bvh tiny.bvh
run "$SISRZ" --explain=tiny_out tiny.bvh
if [ $rc = 0 ] && [ "$(wc -l < tiny_out/tiny.activations.csv)" = 1 ] && svg_ok tiny_out/tiny.svg; then
    pass "3 frames: no activations, header-only activations.csv, a valid SVG"
else
    fail "tiny clip" "$(detail)"
fi

# --- -D: the dictionary given is the one written
run "$SISRZ" -q --train walk.bvh -o own.sisd
if [ $rc = 0 ]; then
    run "$SISRZ" -q -D own.sisd --explain=own walk.bvh
    if [ $rc = 0 ] && [ -s own/dictionary.csv ] && ! cmp -s own/dictionary.csv out/dictionary.csv; then
        pass "-D: dictionary.csv is the given dictionary, not the built-in one"
    else
        fail "-D" "$(detail)"
    fi
else
    fail "-D: --train for the test dictionary" "$(detail)"
fi

finish
