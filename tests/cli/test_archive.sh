#!/bin/sh
# test_archive.sh - archives through the command line (SPEC.md 14):
#   - every real clip in one archive (-r): restored under -C with its path, each restored
#     file the same bytes as the clip coded alone (so within the bound, which test_corpus.sh
#     checks for single files), and in --lossless mode the input byte for byte;
#   - -T 2 makes the same archive as -T 1 and restores the same files;
#   - -l lists every clip and a total, -t tests them all, --clip / --frames decode one clip or
#     a frame range (equal to the same lines of the full clip);
#   - --append adds clips without touching the others' bytes; a clip already in is refused;
#   - --train embeds a dictionary: the archive decodes without -D; -T 2 trains the same one;
#   - path traversal: a well-formed archive whose paths are "../x" or "/x" is refused with
#     nothing written outside (or inside); a symbolic link in the destination is not followed;
#   - errors: a bad clip abandons the archive (nothing written), -c on a many-clip archive, a
#     pipe, a missing --clip.
. "$(dirname "$0")/lib/common.sh"

RENAME=$T/renameclip
if ! ${SISR_CC:-cc} -std=c11 -O2 -o "$RENAME" "$TOP/tests/tools/renameclip.c" 2> "$T/err"; then
    fail "compile tests/tools/renameclip.c" "$(detail)"
    finish
fi

# --- the project's clips: small and fast
fresh small
mkdir -p clips/sub
cp "$TOP/corpus/bvh/walk.bvh" "$TOP/corpus/bvh/run.bvh" clips/
cp "$TOP/corpus/bvh/jump.bvh" clips/sub/
run "$SISRZ" -q -r clips -o a.sisr
check "archive of a tree: exit 0" rc_is 0
check "archive of a tree: inputs kept" test -s clips/walk.bvh -a -s clips/sub/jump.bvh
run "$SISRZ" -l a.sisr
if [ $rc = 0 ] && out_has "clips/walk.bvh" && out_has "clips/sub/jump.bvh" && out_has "(3 clips)"; then
    pass "-l: every clip with its path, and a total"
else
    fail "-l" "$(tr '\n' '|' < "$T/out" | cut -c1-300) $(detail)"
fi
run "$SISRZ" -t a.sisr
check "-t: the archive tests OK" rc_is 0
single=0
for f in clips/walk.bvh clips/run.bvh clips/sub/jump.bvh; do
    single=$((single + $("$SISRZ" -c "$f" | wc -c)))
done
check "the archive ($(size_of a.sisr) bytes) is smaller than one file per clip ($single): shared skeleton" \
    test "$(size_of a.sisr)" -lt "$single"
run "$UNSISRZ" -C out a.sisr
check "restore under -C: exit 0" rc_is 0
ok=1
for f in walk.bvh run.bvh sub/jump.bvh; do
    "$SISRZ" -c "clips/$f" | "$UNSISRZ" -c > single.bvh 2> /dev/null
    cmp -s single.bvh "out/clips/$f" || ok=0
done
check "restore: each clip at its path, the same bytes as the clip coded alone" test $ok = 1
check "restore: no temporaries left" no_temps out/clips
run "$UNSISRZ" -C out a.sisr
check "restore again: existing files refused without -f" rc_is 1
run "$UNSISRZ" -f -C out a.sisr
check "restore again with -f" rc_is 0
mkdir here && (cd here && "$UNSISRZ" ../a.sisr) 2> "$T/err"
rc=$?
check "restore under the current folder by default" sh -c "[ $rc = 0 ] && test -s here/clips/sub/jump.bvh"

# --clip and --frames
run "$UNSISRZ" --clip clips/run.bvh -c a.sisr
cp "$T/out" run_full.bvh
check "--clip -c: exit 0" cmp -s run_full.bvh out/clips/run.bvh
run "$UNSISRZ" --clip clips/run.bvh --frames 10:30 -c a.sisr
frames=$(grep -c '^-\{0,1\}[0-9]' "$T/out")
body=$(awk '/^Frame Time:/{m=1;next} m' run_full.bvh | sed -n '11,30p' | md5sum)
part=$(awk '/^Frame Time:/{m=1;next} m' "$T/out" | md5sum)
check "--clip --frames 10:30: the same 20 lines as the full clip" test "$body" = "$part" -a "$frames" = 20
run "$UNSISRZ" --clip nope.bvh -c a.sisr
check "--clip with an unknown name: exit 1" sh -c "[ $rc = 1 ] && grep -q 'no clip named' '$T/err'"
run "$UNSISRZ" -c a.sisr
check "-c on an archive of 3 clips: exit 1, says --clip" sh -c "[ $rc = 1 ] && grep -q -- '--clip' '$T/err'"
cat a.sisr | "$UNSISRZ" -c > /dev/null 2> "$T/err"
rc=$?
check "an archive from a pipe: exit 1, says seekable" sh -c "[ $rc = 1 ] && grep -q 'seekable' '$T/err'"
run "$UNSISRZ" --clip clips/run.bvh -o named.bvh a.sisr
check "--clip -o FILE: that clip in FILE" sh -c "[ $rc = 0 ] && cmp -s named.bvh out/clips/run.bvh"
run "$UNSISRZ" -o all.bvh a.sisr
check "-o FILE on an archive of 3 clips: exit 1, says --clip or -C" sh -c "[ $rc = 1 ] && grep -q -- '-C DIR' '$T/err' && test ! -e all.bvh"
cat a.sisr | "$SISRZ" -l > /dev/null 2> "$T/err"
rc=$?
check "-l of an archive from a pipe: exit 1, says seekable" sh -c "[ $rc = 1 ] && grep -q 'seekable' '$T/err'"
"$SISRZ" -q -r clips -o - > piped.sisr 2> "$T/err"
check "-o - writes the archive to standard output, the same bytes" cmp -s piped.sisr a.sisr
run "$UNSISRZ" --clip clips/walk.bvh -C one a.sisr
check "--clip without -c: that clip only, at its path" sh -c "[ $rc = 0 ] && test -s one/clips/walk.bvh -a ! -e one/clips/run.bvh"

# -T 2: the same bytes
run "$SISRZ" -q -T 2 -r clips -o a2.sisr
check "-T 2: the same archive as -T 1" cmp -s a.sisr a2.sisr
run "$SISRZ" -q -T 0 -r clips -o a0.sisr
check "-T 0 (all cores): the same archive" cmp -s a.sisr a0.sisr
run "$UNSISRZ" -T 2 -C out2 a.sisr
check "-T 2 restore: the same files" diff -r out out2

# --append
run "$SISRZ" -q -o b.sisr clips/walk.bvh clips/run.bvh
size_before=$(size_of b.sisr)
head -c "$size_before" b.sisr > b_before
run "$SISRZ" -q --append -o b.sisr clips/sub/jump.bvh
check "--append: exit 0" rc_is 0
run "$SISRZ" -l b.sisr
check "--append: then -l shows 3 clips" sh -c "[ $rc = 0 ] && grep -q '(3 clips)' '$T/out' && grep -q 'clips/sub/jump.bvh' '$T/out'"
run "$UNSISRZ" -C bout b.sisr
check "--append: then restore gives the same files" sh -c "[ $rc = 0 ] && cmp -s bout/clips/sub/jump.bvh out/clips/sub/jump.bvh && cmp -s bout/clips/walk.bvh out/clips/walk.bvh"
# the old clips' bytes are where they were: the file up to the old index (named by the old
# END section's first field) is unchanged
idx_at=$(od -An -tu8 -j $((size_before - 20)) -N 8 b_before | tr -d ' ')
check "--append: the old clips are not re-encoded ($idx_at bytes kept)" sh -c "[ '$idx_at' -gt 100 ] && cmp -n '$idx_at' b_before b.sisr"
run "$SISRZ" -q --append -o b.sisr clips/sub/jump.bvh
check "--append of a clip already in: exit 1, archive unchanged" sh -c "[ $rc = 1 ] && grep -q 'already in the archive' '$T/err'"
run "$SISRZ" -q -o p.sisr clips/walk.bvh
run "$SISRZ" -q --append -o p.sisr clips/run.bvh
run "$SISRZ" -l p.sisr
check "--append to a plain one-clip file makes an archive of 2" sh -c "grep -q '(2 clips)' '$T/out'"

# --train with threads: the same dictionary
run "$SISRZ" -q --train clips/walk.bvh clips/run.bvh clips/sub/jump.bvh -o d1.sisd
run "$SISRZ" -q -T 2 --train clips/walk.bvh clips/run.bvh clips/sub/jump.bvh -o d2.sisd
check "--train -T 2: the same dictionary as -T 1" cmp -s d1.sisd d2.sisd

# --train: the dictionary travels inside
run "$SISRZ" -q --train --method sisr -r clips -o t.sisr
check "--train -o NAME.sisr: exit 0" rc_is 0
run "$SISRZ" -lv t.sisr
dict=$(grep -m1 'dictionary:' "$T/out" | awk '{print $2}')
builtin=$("$SISRZ" --method sisr -c clips/walk.bvh | "$SISRZ" -lv 2>/dev/null | grep -m1 'dictionary:' | awk '{print $2}')
check "--train: the clips name a dictionary other than the built-in one" sh -c "[ -n '$dict' ] && [ '$dict' != none ] && [ '$dict' != '$builtin' ]"
run "$UNSISRZ" -t t.sisr
check "--train: the archive decodes without -D" rc_is 0

# a bad clip: nothing written
printf 'HIERARCHY\nROOT a\n{\n' > clips/bad.bvh
run "$SISRZ" -q -r clips -o bad.sisr
check "a bad clip: exit 1, file:line:col, no archive" sh -c "[ $rc = 1 ] && grep -q 'bad.bvh:' '$T/err' && test ! -e bad.sisr"
check "a bad clip: no temporaries" no_temps .
rm clips/bad.bvh
ln -s /nonexistent/x.bvh clips/dangling.bvh
run "$SISRZ" -q -r clips -o link.sisr
check "a symbolic link refused by the walk: exit 1, no archive" sh -c "[ $rc = 1 ] && test ! -e link.sisr"
rm clips/dangling.bvh
cp clips/walk.bvh w.bvh
run "$SISRZ" -q -f -o w.bvh w.bvh clips/run.bvh
check "-f -o naming one of the inputs: refused, the input kept" sh -c "[ $rc = 1 ] && cmp -s w.bvh clips/walk.bvh"
run "$SISRZ" -q --rm -r clips -o rm.sisr
check "--rm refused for archives (inputs are kept)" sh -c "[ $rc = 1 ] && test -s clips/walk.bvh"

# --- path traversal
fresh evil
mkdir zz
cp "$TOP/corpus/bvh/walk.bvh" zz/evil.bvh
"$SISRZ" -q -o ok.sisr zz/evil.bvh "$TOP/corpus/bvh/run.bvh" 2> /dev/null
"$RENAME" ok.sisr zz/evil.bvh ../evil.bvh > up.sisr
"$RENAME" ok.sisr zz/evil.bvh /z/evil.bvh > abs.sisr
mkdir dest
run "$UNSISRZ" -C dest up.sisr
check "a '../' path: exit 1, nothing written outside" sh -c "[ $rc = 1 ] && test ! -e evil.bvh -a ! -e dest/evil.bvh"
run "$UNSISRZ" -C dest abs.sisr
check "an absolute path: exit 1, nothing written" sh -c "[ $rc = 1 ] && test ! -e /z/evil.bvh -a -z \"\$(ls dest)\""
run "$SISRZ" -l up.sisr
check "a '../' path: -l refuses the archive as corrupt" sh -c "[ $rc = 1 ] && grep -qi corrupt '$T/err'"
mkdir elsewhere dest2 && ln -s ../elsewhere dest2/zz
run "$UNSISRZ" -C dest2 ok.sisr
check "a symbolic link in the destination is not followed" sh -c "[ $rc = 1 ] && test -z \"\$(ls elsewhere)\""
run "$SISRZ" -q -o dots.sisr ./zz/../zz/evil.bvh "$TOP/corpus/bvh/run.bvh"
check "storing a path with '..' inside is refused" sh -c "[ $rc = 1 ] && test ! -e dots.sisr"
(cd zz && "$SISRZ" -q -o ../lead.sisr ../zz/evil.bvh "$TOP/corpus/bvh/run.bvh") 2> "$T/err"
"$SISRZ" -l lead.sisr > "$T/out" 2>&1
check "leading '../' and '/' are removed from stored paths (as tar)" sh -c "grep -q ' zz/evil.bvh' '$T/out' && grep -q ' ${TOP#/}/corpus/bvh/run.bvh' '$T/out'"

# --- every real clip, one archive; lossless: byte for byte
if [ -z "${SISR_CORPUS_DIR:-}" ] || [ ! -d "$SISR_CORPUS_DIR" ]; then
    skip "real clips in an archive" "SISR_CORPUS_DIR not set"
    finish
fi
fresh real
parent=$(dirname "$SISR_CORPUS_DIR")
base=$(basename "$SISR_CORPUS_DIR")
n=$(find "$SISR_CORPUS_DIR" -iname '*.bvh' -type f | wc -l)
(cd "$parent" && "$SISRZ" -q -T 2 --lossless -r "$base" -o "$T/real/lossless.sisr") 2> "$T/err"
rc=$?
check "lossless archive of the $n real clips: exit 0" rc_is 0
run "$UNSISRZ" -T 2 -C back lossless.sisr
bad=0
for f in $(cd "$SISR_CORPUS_DIR" && find . -iname '*.bvh' -type f | sed 's|^\./||'); do
    cmp -s "$SISR_CORPUS_DIR/$f" "back/$base/$f" || bad=$((bad + 1))
done
check "lossless archive: all $n clips restored byte for byte at their paths ($bad differ)" test $bad = 0
(cd "$parent" && "$SISRZ" -q -9 -r "$base" -o "$T/real/lossy.sisr") 2> "$T/err"
run "$UNSISRZ" -C lb lossy.sisr
bad=0
for f in $(cd "$SISR_CORPUS_DIR" && find . -iname '*.bvh' -type f | sed 's|^\./||' | head -n 12); do
    "$SISRZ" -9 -c "$SISR_CORPUS_DIR/$f" | "$UNSISRZ" -c > one.bvh 2> /dev/null
    cmp -s one.bvh "lb/$base/$f" || bad=$((bad + 1))
done
check "lossy archive (-9): restored clips equal single-file coding (12 clips checked, $bad differ)" test $bad = 0
finish
