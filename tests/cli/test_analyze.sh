#!/bin/sh
# test_analyze.sh - sisr-analyze as a user runs it: segments (table, SVG), features (CSV),
# retrieve (directory and archive give the same ranking), eval (on the real corpus with its
# MANIFEST when SISR_CORPUS_DIR is set: Bullseye and kNN for sisr, sparse PCA and PCA,
# confusion SVGs, deterministic), coordination, fk-error (the world-space error of a decoded
# clip against its bound, the worst frame of a clip we spoil, its SVG), and the errors (exit
# 1, a message, no output file left behind).
. "$(dirname "$0")/lib/common.sh"
: "${ANALYZE:=$TOP/sisr-analyze}"
C=$TOP/corpus/bvh
# the corpus the run unpacked (make asan/ubsan run a copy of the tree elsewhere and say where)
MANIFEST=${SISR_SHARED_CORPUS:-$TOP/../shared/corpus}/MANIFEST.tsv

# ---------------------------------------------------------------- segments
run "$ANALYZE" segments "$C/walk.bvh" --svg "$T/walk.svg"
check "segments: exit 0" rc_is 0
nseg=$(grep -cE '^ +[0-9]+ ' "$T/out")
check "segments: a row per segment, as many as the header says" \
    grep -q "$((nseg - 1)) cuts, $nseg segments" "$T/out"
check "segments: the first and last are partial, the others whole" \
    sh -c "[ \$(grep -c ' whole\$' '$T/out') = $((nseg - 2)) ] && [ \$(grep -c ' partial\$' '$T/out') = 2 ]"
check "segments: segments tile the clip (0 to 480)" \
    sh -c "awk '/^ +[0-9]+ /{ if (\$2 != e) bad = 1; e = \$3 } END { exit bad || e != 480 }' '$T/out'"
check "segments --svg: an SVG with the envelopes and the cuts" \
    sh -c "head -c 200 '$T/walk.svg' | grep -q '<svg' && grep -q 'polyline\\|<path' '$T/walk.svg' && grep -q '>cut<' '$T/walk.svg'"
run "$ANALYZE" segments -o "$T/seg.txt" "$C/run.bvh"
check "segments -o FILE writes the table there" sh -c "[ ! -s '$T/out' ] && grep -q 'segments; average' '$T/seg.txt'"

# ---------------------------------------------------------------- features
run "$ANALYZE" features "$C/walk.bvh" "$C/run.bvh" "$C/jump.bvh"
check "features: exit 0" rc_is 0
cols=$(head -n 1 "$T/out" | tr ',' '\n' | wc -l)
check "features: clip, segment, start, end, whole, then one magnitude per rotation channel (5 + 72)" \
    [ "$cols" = 77 ]
check "features: every row has as many fields as the header" \
    sh -c "awk -F, '{ if (NF != $cols) bad = 1 } END { exit bad }' '$T/out'"
check "features: a row per segment of each clip" \
    sh -c "[ \$(grep -c '^$C/walk.bvh,' '$T/out') = $nseg ]"
cp "$T/out" "$T/features1.csv"
run "$ANALYZE" features "$C/walk.bvh" "$C/run.bvh" "$C/jump.bvh"
check "features: the same input gives the same bytes" cmp -s "$T/out" "$T/features1.csv"
run "$ANALYZE" features --per-basis "$C/walk.bvh"
check "features --per-basis: a column per channel and basis" \
    sh -c "head -n 1 '$T/out' | grep -q 'rot/b0,' && [ \$(head -n 1 '$T/out' | tr ',' '\\n' | wc -l) -gt 700 ]"
rm -f "$T/mixed.csv"
tiny_bvh "$T/tiny.bvh"
run "$ANALYZE" features -o "$T/mixed.csv" "$C/walk.bvh" "$T/tiny.bvh"
check "features: another skeleton is refused (exit 1, message, no output file)" \
    sh -c "[ $rc = 1 ] && grep -q 'skeleton differs' '$T/err' && [ ! -e '$T/mixed.csv' ] && [ -z \"\$(ls -A '$T' | grep mixed)\" ]"

# ---------------------------------------------------------------- retrieve
mkdir -p "$T/lib"
# walk30_allpos has position channels on every joint but walk's rotations: comparable
cp "$C/walk.bvh" "$C/run.bvh" "$C/jump.bvh" "$C/walk30_allpos.bvh" "$T/tiny.bvh" "$T/lib/"
run "$ANALYZE" retrieve "$C/run.bvh" --in "$T/lib"
check "retrieve: exit 0" rc_is 0
check "retrieve: the query itself ranks first at distance 0" \
    sh -c "grep -E '^ +1 +0\\.0000  $T/lib/run.bvh\$' '$T/out' >/dev/null"
check "retrieve: the clip of another skeleton is left out and counted" \
    sh -c "grep -q '4 candidate clips with its skeleton, 1 clips of other skeletons left out' '$T/out' && ! grep -q tiny '$T/out'"
sed -n 's|^ *\([0-9]*\) *\([0-9.]*\)  .*/\([^/]*\)$|\1 \2 \3|p' "$T/out" > "$T/rank_dir"
(cd "$T/lib" && "$SISRZ" -q --lossless -r . -o "$T/lib.sisr" 2>"$T/err")
run "$ANALYZE" retrieve "$C/run.bvh" --in "$T/lib.sisr"
sed -n 's|^ *\([0-9]*\) *\([0-9.]*\)  .*:\([^/]*\)$|\1 \2 \3|p' "$T/out" > "$T/rank_arc"
check "retrieve --in ARCHIVE.sisr (lossless) ranks as --in DIR does, at the same distances" \
    sh -c "[ -s '$T/rank_dir' ] && [ \$(wc -l < '$T/rank_dir') = 4 ] && cmp -s '$T/rank_dir' '$T/rank_arc'"
run "$ANALYZE" retrieve -s -n 4 "$C/walk.bvh" --in "$T/lib"
check "retrieve --segments -n 4: four segments with their frames" \
    sh -c "[ \$(grep -cE '^ +[0-9]+ +[0-9.]+  .*\\[[0-9]+, [0-9]+\\)\$' '$T/out') = 4 ]"
run "$ANALYZE" retrieve "$C/run.bvh"
check "retrieve without --in: usage error" sh -c "[ $rc = 1 ] && grep -q -- '--in' '$T/err'"

# ---------------------------------------------------------------- coordination
run "$ANALYZE" coordination "$C/walk.bvh"
check "coordination: the alignment score and the approximation error" \
    sh -c "[ $rc = 0 ] && grep -qE 'alignment score: [0-9.]+ s' '$T/out' && grep -qE 'approximation error: [0-9.]+ deg RMS' '$T/out'"
run "$ANALYZE" coordination --atoms 4 "$C/walk.bvh"
e1=$(sed -n 's/.*approximation error: \([0-9.]*\) deg.*/\1/p' "$T/out")
run "$ANALYZE" coordination "$C/walk.bvh"
e0=$(sed -n 's/.*approximation error: \([0-9.]*\) deg.*/\1/p' "$T/out")
check "coordination --atoms 4 fits better than 1 activation ($e1 < $e0 deg)" \
    sh -c "awk 'BEGIN { exit !($e1 < $e0) }'"

# ---------------------------------------------------------------- fk-error
# walk.bvh coded with a world-space bound of 0.5 units, and decoded
"$SISRZ" -q --max-fk-error 0.5 -c "$C/walk.bvh" > "$T/w.sisr" 2> "$T/err"
"$UNSISRZ" -q -c "$T/w.sisr" > "$T/w.bvh" 2>> "$T/err"
# the nodes of walk.bvh (every ROOT, JOINT and End Site) and its bones (all but the ROOTs)
nnodes=$(grep -cE '^[[:space:]]*(ROOT|JOINT|End Site)' "$C/walk.bvh")
nbones=$(grep -cE '^[[:space:]]*(JOINT|End Site)' "$C/walk.bvh")
# fk_max FILE: "MAX NODE FRAME" of the summary line of a report
fk_max() { sed -n 's/^max \([^ ]*\) units = [^ ]* cm at \([^ ]*\) frame \([0-9]*\);.*/\1 \2 \3/p' "$1"; }
rm -f "$T/e.svg"
run "$ANALYZE" fk-error -o "$T/e.svg" "$C/walk.bvh" "$T/w.sisr"
cp "$T/out" "$T/fk_sisr.txt"
check "fk-error ORIG FILE.sisr: exit 0, the file's bound (0.5 units) holds" \
    sh -c "[ $rc = 0 ] && grep -qE '^max [0-9.e-]+ units = [0-9.e-]+ cm at [^ ]+ frame [0-9]+; mean [0-9.e-]+ units = [0-9.e-]+ cm; bound 0.5 units = 0.5 cm: holds\$' '$T/out'"
check "fk-error: a row per node, the 15 worst, then the count of the others ($nnodes nodes)" \
    sh -c "[ \$(grep -cE '^  [^ ]+ +[0-9.e-]+ +[0-9.e-]+ +[0-9]+\$' '$T/out') = 15 ] && grep -q '^  \\.\\.\\. $((nnodes - 15)) more' '$T/out' && grep -q '/End ' '$T/out'"
check "fk-error -o: the SVG is there and well-formed XML" \
    sh -c "[ -s '$T/e.svg' ] && head -c 100 '$T/e.svg' | grep -q '^<svg' &&
           { ! command -v python3 >/dev/null || python3 -c 'import xml.dom.minidom,sys; xml.dom.minidom.parse(sys.argv[1])' '$T/e.svg'; }"
check "fk-error -o: one line per bone ($nbones), a polyline over time, a dashed bound" \
    sh -c "[ \$(grep -o 'class=\"bone\"' '$T/e.svg' | wc -l) = $nbones ] && grep -q '<polyline' '$T/e.svg' &&
           grep -q 'stroke-dasharray' '$T/e.svg' && grep -q '>frame<' '$T/e.svg' && grep -q 'max world-space error (file units)' '$T/e.svg'"
run "$ANALYZE" fk-error "$C/walk.bvh" "$T/w.bvh"
check "fk-error ORIG DECODED.bvh: exit 0, no bound (a BVH file has none)" \
    sh -c "[ $rc = 0 ] && grep -q '; no bound\$' '$T/out'"
m_sisr=$(fk_max "$T/fk_sisr.txt")
m_bvh=$(fk_max "$T/out")
check "fk-error: .sisr and its decoded .bvh give the same max ($m_sisr)" \
    sh -c "[ -n '$m_sisr' ] && [ '$m_sisr' = '$m_bvh' ]"
run "$ANALYZE" fk-error --bound 0.5 "$C/walk.bvh" "$T/w.bvh"
check "fk-error --bound 0.5 on the decoded .bvh: holds" sh -c "[ $rc = 0 ] && grep -q 'bound 0.5 units = 0.5 cm: holds\$' '$T/out'"
rm -f "$T/e2.svg"
run "$ANALYZE" fk-error -o "$T/e2.svg" "$C/walk.bvh" "$T/w.sisr"
check "fk-error: the same input gives the same SVG bytes" cmp -s "$T/e.svg" "$T/e2.svg"
# frame 200 spoilt: 5 degrees more on the Hips' Zrotation (the 4th value)
awk 'f >= 1 && NF > 0 { if (f == 201) $4 = sprintf("%.5f", $4 + 5); f++ }
     { print } /^[ \t]*Frame Time:/ { f = 1 }' "$T/w.bvh" > "$T/spoilt.bvh"
rm -f "$T/spoilt.svg"
run "$ANALYZE" fk-error --bound 0.5 -o "$T/spoilt.svg" "$C/walk.bvh" "$T/spoilt.bvh"
check "fk-error on a frame spoilt by 5 degrees: EXCEEDED, still exit 0" \
    sh -c "[ $rc = 0 ] && grep -q '^max .*: EXCEEDED (in 1 of 480 frames' '$T/out' && [ -s '$T/spoilt.svg' ]"
check "fk-error: the spoilt frame (200) is the worst" sh -c "fk_max_out=\$(sed -n 's/^max .* frame \\([0-9]*\\);.*/\\1/p' '$T/out'); [ \"\$fk_max_out\" = 200 ]"
rm -f "$T/nofile.svg"
run "$ANALYZE" fk-error -o "$T/nofile.svg" "$C/walk.bvh" "$T/missing.sisr"
check "fk-error, a missing file: exit 1, its name, no SVG" \
    sh -c "[ $rc = 1 ] && grep -q 'missing.sisr' '$T/err' && [ ! -e '$T/nofile.svg' ]"
# the first 470 frames, with a Frames: line that says so
awk 'f >= 1 && NF > 0 { if (f > 470) next; f++ }
     /^[ \t]*Frames:/ { print "Frames: 470"; next } { print } /^[ \t]*Frame Time:/ { f = 1 }' "$T/w.bvh" > "$T/w470.bvh"
run "$ANALYZE" fk-error -o "$T/nofile.svg" "$C/walk.bvh" "$T/w470.bvh"
check "fk-error, another frame count: exit 1, 'differ in frames (480 vs 470)', no SVG" \
    sh -c "[ $rc = 1 ] && grep -q 'differ in frames (480 vs 470)' '$T/err' && [ ! -e '$T/nofile.svg' ]"
check "fk-error: no temporary file left" no_temps "$T"
awk 'f >= 1 && NF > 0 { if (f > 240) next; f++ }
     /^[ \t]*Frames:/ { print "Frames: 240"; next } { print } /^[ \t]*Frame Time:/ { f = 1 }' "$T/w.bvh" > "$T/w240.bvh"
run "$ANALYZE" fk-error "$C/walk30_allpos.bvh" "$T/w240.bvh"
check "fk-error, another skeleton (position channels on every joint): exit 1, 'differ in'" \
    sh -c "[ $rc = 1 ] && grep -q 'walk30_allpos.bvh and .*w240.bvh differ in' '$T/err'"
run "$ANALYZE" fk-error "$T/w.sisr" "$T/w.bvh"
check "fk-error, a .sisr ORIG: exit 1, the original must be BVH" sh -c "[ $rc = 1 ] && grep -q 'must be a BVH' '$T/err'"
run "$ANALYZE" fk-error --bound 0 "$C/walk.bvh" "$T/w.bvh"
check "fk-error --bound 0: usage error" sh -c "[ $rc = 1 ] && grep -q -- '--bound' '$T/err'"
run "$ANALYZE" fk-error --help
check "fk-error --help: exit 0, its usage" sh -c "[ $rc = 0 ] && grep -q 'Usage: sisr-analyze fk-error' '$T/out'"

# ---------------------------------------------------------------- errors
printf 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n' > "$T/bad.bvh"
for cmd in segments coordination fk-error; do
    if [ "$cmd" = fk-error ]; then run "$ANALYZE" $cmd "$T/bad.bvh" "$C/walk.bvh"; else run "$ANALYZE" $cmd "$T/bad.bvh"; fi
    check "$cmd on a bad BVH: exit 1, file:line:col: expected" \
        sh -c "[ $rc = 1 ] && grep -qE 'bad.bvh:[0-9]+:[0-9]+: expected' '$T/err'"
done
run "$ANALYZE" segments "$T/missing.bvh"
check "a missing file: exit 1 and its name" sh -c "[ $rc = 1 ] && grep -q 'missing.bvh' '$T/err'"
run "$ANALYZE" frobnicate
check "an unknown command: exit 1" sh -c "[ $rc = 1 ] && grep -q 'unknown command' '$T/err'"
run "$ANALYZE"
check "no command: usage on stderr, exit 1" sh -c "[ $rc = 1 ] && grep -q Usage '$T/err'"
run "$ANALYZE" eval "$C"
check "eval without --manifest: exit 1" sh -c "[ $rc = 1 ] && grep -q manifest '$T/err'"
run "$ANALYZE" features --samples 2 "$C/walk.bvh"
check "a bad option value: exit 1" sh -c "[ $rc = 1 ] && grep -q -- '--samples' '$T/err'"
run "$ANALYZE" --help
check "--help: exit 0, every command listed" \
    sh -c "[ $rc = 0 ] && for c in segments features retrieve eval coordination fk-error; do grep -q \"  \$c \" '$T/out' || exit 1; done"

# ---------------------------------------------------------------- eval on the real corpus
if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -f "$MANIFEST" ]; then
    mkdir -p "$T/svg"
    run "$ANALYZE" eval --manifest "$MANIFEST" --svg "$T/svg" "$SISR_CORPUS_DIR"
    check "eval on the corpus: exit 0" rc_is 0
    check "eval: Bullseye and kNN for sisr, sparse PCA and PCA in the CMU and Bandai groups" \
        sh -c "[ \$(grep -c '^Bullseye (' '$T/out') -ge 2 ] && [ \$(grep -c '^kNN (' '$T/out') -ge 2 ] &&
               [ \$(grep -cE '^  (sisr|sparse PCA|PCA) +[0-9.]+ %' '$T/out') -ge 12 ]"
    check "eval: a confusion matrix per representation, as text and SVG" \
        sh -c "[ \$(grep -c '^confusion, ' '$T/out') -ge 6 ] && [ \$(ls '$T/svg' | grep -c '^confusion-.*\\.svg\$') -ge 6 ] &&
               grep -q '<svg' '$T/svg/confusion-1-sisr.svg'"
    cp "$T/out" "$T/eval1"
    run "$ANALYZE" eval --manifest "$MANIFEST" "$SISR_CORPUS_DIR"
    check "eval: the same seed gives the same report" cmp -s "$T/out" "$T/eval1"
    run "$ANALYZE" eval --by-clip --splits 3 --seed 7 --manifest "$MANIFEST" "$SISR_CORPUS_DIR"
    check "eval --by-clip: kNN splits deal out whole clips" \
        sh -c "[ $rc = 0 ] && grep -q \"half of each class's clips train\" '$T/out' && grep -q '3 random draws' '$T/out'"
else
    skip "eval on the corpus" "SISR_CORPUS_DIR or ../shared/corpus/MANIFEST.tsv missing"
fi
finish
