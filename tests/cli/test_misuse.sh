#!/bin/sh
# test_misuse.sh - sisr used as an unlucky or hostile user would (issue 13): concurrent
# appends, device nodes and FIFOs as outputs, full disks, small address spaces,
# decompression bombs, frame ranges outside the clip, values too large for their bound,
# odd Frames: lines, odd file names, files that are not BVH text, padding after the data,
# CR-only line endings, wide clips.  Each check fails on the code before the fix.
. "$(dirname "$0")/lib/common.sh"

fresh misuse
gen_bvh clip.bvh 300
no_temp_left() { no_temps .; }

# ------------------------------------------------------------ data loss
# 1. concurrent --append: every clip of every writer ends up in the archive (they take turns)
"$SISRZ" -q -o A.sisr clip.bvh
for i in 1 2 3 4 5 6; do cp clip.bvh "c$i.bvh"; done
"$SISRZ" -q --append -o A.sisr c1.bvh c2.bvh & p1=$!
"$SISRZ" -q --append -o A.sisr c3.bvh c4.bvh & p2=$!
"$SISRZ" -q --append -o A.sisr c5.bvh c6.bvh & p3=$!
wait $p1; r1=$?; wait $p2; r2=$?; wait $p3; r3=$?
run "$SISRZ" -l A.sisr
check "3 concurrent --append: all exit 0 and all 7 clips are in the archive" \
    sh -c "[ $r1$r2$r3 = 000 ] && grep -q '(7 clips)' '$T/out'"
run "$SISRZ" -t A.sisr
check "... and the archive tests OK" rc_is 0

# 2. -f -o a device node or a FIFO: written into, never replaced; --rm keeps the input
if [ "$(id -u)" = 0 ]; then
    mknod nul c 1 3 && cp clip.bvh r.bvh
    run "$SISRZ" -f --rm r.bvh -o nul
    check "-f --rm -o a character device (a /dev/null of our own): still a device, input kept (exit 2)" \
        sh -c "[ -c nul ] && [ -f r.bvh ] && [ $rc = 2 ] && grep -q 'not a regular file' '$T/err'"
    "$SISRZ" -q -c clip.bvh > clip.sisr
    run "$UNSISRZ" -f clip.sisr -o nul
    check "unsisrz -f -o a character device: still a device" sh -c "[ $rc = 0 ] && [ -c nul ]"
    rm -f nul
else
    skip "-f -o a device node" "not root (mknod)"
fi
mkfifo fifo
timeout 30 cat fifo > fifo.out & pc=$! # (bounded: a tool that replaced the FIFO never opens it)
run "$SISRZ" -f clip.bvh -o fifo
wait $pc
check "-f -o a FIFO: the data goes through it, the FIFO stays" sh -c "[ $rc = 0 ] && [ -p fifo ] && [ -s fifo.out ]"
"$UNSISRZ" -c fifo.out > fifo.bvh 2> /dev/null
check "... and what went through decodes" sh -c "[ -s fifo.bvh ]"
run "$SISRZ" clip.bvh -o fifo
check "-o an existing FIFO without -f: refused" sh -c "[ $rc = 1 ] && [ -p fifo ] && grep -q 'already exists' '$T/err'"
rm -f fifo
check "no temporary file left" no_temp_left

# 10. --append onto a damaged archive: refused, the archive untouched
cp A.sisr D.sisr
sz=$(size_of D.sisr)
printf 'X' | dd of=D.sisr bs=1 seek=$((sz / 2)) conv=notrunc 2> /dev/null
cp D.sisr D0.sisr
cp clip.bvh c7.bvh
run "$SISRZ" --append -o D.sisr c7.bvh
check "--append onto a damaged archive: exit 1, says damaged, archive unchanged" \
    sh -c "[ $rc = 1 ] && grep -qi 'damaged' '$T/err' && cmp -s D.sisr D0.sisr"

# 16. a full disk: the output's name and the system's reason, for a file and for an append
# (a /dev/full of our own, in the scratch folder: a regression must not replace the system's)
if [ "$(id -u)" = 0 ] && mknod full c 1 7 2> /dev/null; then
    run "$SISRZ" -f clip.bvh -o full
    check "-f -o a full device: 'No space left on device' against the output, still a device" \
        sh -c "[ $rc = 1 ] && grep -q 'full: write error: No space left on device' '$T/err' && [ -c full ]"
    rm -f full
else
    skip "-f -o a full device" "not root (mknod)"
fi
if [ "$(id -u)" = 0 ] && mkdir small && mount -t tmpfs -o size=24k tmpfs small 2> /dev/null; then
    AT_EXIT="${AT_EXIT}umount '$T/misuse/small' 2>/dev/null;"
    "$SISRZ" -q -o small/S.sisr clip.bvh
    gen_bvh noisy.bvh 1000 1
    for i in 1 2 3 4 5 6 7 8 9; do cp noisy.bvh "big$i.bvh"; done
    run "$SISRZ" --append -o small/S.sisr big1.bvh big2.bvh big3.bvh big4.bvh big5.bvh big6.bvh big7.bvh big8.bvh big9.bvh
    check "--append on a full file system: the archive's name and 'No space left on device'" \
        sh -c "[ $rc = 1 ] && grep -q 'small/S.sisr: write error: No space left on device' '$T/err' && ! grep -q 'big[0-9].bvh: write error' '$T/err'"
    check "... the archive as it was, no temporary left" sh -c "'$UNSISRZ' -t small/S.sisr && [ \"\$(ls -A small)\" = S.sisr ]"
    umount small
else
    skip "--append on a full file system" "needs root and a tmpfs mount"
fi

# ------------------------------------------------------------ crashes and hangs
# 5. a small address space: no hang (OpenBLAS once spun forever here), a clear exit
if [ -z "${SISR_SANITIZED:-}" ]; then
    for kb in 60000 120000 200000; do
        ( ulimit -v $kb; exec timeout 60 "$SISRZ" -c clip.bvh ) > lim.sisr 2> "$T/err"; rc=$?
        check "sisrz under ulimit -v $kb: exit 0 or 1, no hang" sh -c "[ $rc = 0 ] || { [ $rc = 1 ] && grep -qi 'memory' '$T/err'; }"
        ( ulimit -v $kb; exec timeout 60 "$UNSISRZ" -c clip.sisr ) > lim.bvh 2> "$T/err"; rc=$?
        check "unsisrz under ulimit -v $kb: exit 0 or 1, no hang" sh -c "[ $rc = 0 ] || { [ $rc = 1 ] && grep -qi 'memory' '$T/err'; }"
    done
    check "the codec does not link a BLAS (unsisrz needs none)" sh -c "! ldd '$SISRZ' 2>/dev/null | grep -qi 'blas\|lapack'"
else
    skip "ulimit -v" "sanitizer builds reserve terabytes of shadow memory"
fi

# 6. a decompression bomb: refused from the index with --max-output, before any output
awk 'BEGIN { printf "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
             for (j = 1; j < 100; j++) printf " JOINT j%d\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n }\n", j;
             printf "}\nMOTION\nFrames: 3000\nFrame Time: 0.01\n";
             for (f = 0; f < 3000; f++) { for (c = 0; c < 303; c++) printf "0 "; printf "\n" } }' > zeros.bvh
"$SISRZ" -q -f zeros.bvh
run "$SISRZ" -l zeros.sisr
dec=$(sed -n 2p "$T/out" | awk '{print $7}')
check "-l shows the decoded size of a bomb ($(size_of zeros.sisr) bytes -> $dec)" sh -c "[ '${dec:-0}' -gt 1000000 ]"
run "$UNSISRZ" --max-output 1M zeros.sisr -o z.bvh
check "--max-output 1M: refused before decoding, exit 1, nothing written" \
    sh -c "[ $rc = 1 ] && grep -q 'output limit' '$T/err' && [ ! -e z.bvh ]"
cat zeros.sisr | "$UNSISRZ" --max-output 1M -c > "$T/out" 2> "$T/err"; rc=$?
check "--max-output from a pipe: stops at the limit, exit 1" sh -c "[ $rc = 1 ] && [ \$(wc -c < '$T/out') -lt 1400000 ]"
run "$UNSISRZ" --max-output 100M -c zeros.sisr
check "--max-output above the size: decodes" sh -c "[ $rc = 0 ] && [ \$(wc -c < '$T/out') = '$dec' ]"

# 7. the only value on the Frame Time: line, no final newline (memcpy from NULL, UBSan)
printf 'HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333\n5' > one.bvh
"$SISRZ" -q --lossless -c one.bvh > one.sisr; r1=$?
"$UNSISRZ" -c one.sisr > one.out 2> "$T/err"; r2=$?
check "one value, no final newline: lossless round trip" sh -c "[ $r1$r2 = 00 ] && cmp -s one.bvh one.out"
"$SISRZ" -q -c one.bvh > one.sisr; r1=$?
"$UNSISRZ" -c one.sisr > one.out 2> "$T/err"; r2=$?
check "... and lossy" sh -c "[ $r1$r2 = 00 ] && grep -q '^5.0' one.out"

# 8. a wide clip (1,503 channels): the encoder's own default decoder reads it
awk 'BEGIN { printf "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
             for (j = 1; j < 500; j++) printf " JOINT j%d\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n }\n", j;
             printf "}\nMOTION\nFrames: 120\nFrame Time: 0.01\n";
             for (f = 0; f < 120; f++) { for (c = 0; c < 1503; c++) printf "%.2f ", (f * c) % 97 / 3; printf "\n" } }' > wide.bvh
"$SISRZ" -q -f --rm wide.bvh; r1=$?
run "$UNSISRZ" -c wide.sisr
check "1,503 channels: compressed, verified (--rm), decodes with the default memory limit" \
    sh -c "[ $r1 = 0 ] && [ ! -e wide.bvh ] && [ $rc = 0 ] && [ -s '$T/out' ]"
cat wide.sisr | "$UNSISRZ" -c > /dev/null 2> "$T/err"; rc=$?
check "... also from a pipe" rc_is 0

# ------------------------------------------------------------ wrong output
# 11. --frames outside the clip: an error; partly outside: a warning naming what was written
"$SISRZ" -q -f clip.bvh
run "$UNSISRZ" --frames 400:500 -c clip.sisr
check "--frames past the end: exit 1, nothing written" sh -c "[ $rc = 1 ] && [ ! -s '$T/out' ] && grep -q 'the clip has 300 frames' '$T/err'"
run "$UNSISRZ" --frames 300: -c clip.sisr
check "--frames N: at the end: exit 1" rc_is 1
run "$UNSISRZ" --frames 290:310 -c clip.sisr
check "--frames partly past the end: exit 2, warns, 10 frames written" \
    sh -c "[ $rc = 2 ] && grep -q 'wrote frames 290..299' '$T/err' && grep -q '^Frames: 10' '$T/out'"
"$SISRZ" -q -o R.sisr clip.bvh c1.bvh
run "$UNSISRZ" --clip clip.bvh --frames 400:500 -c R.sisr
check "archive --clip --frames past the end: exit 1" rc_is 1

# 12. CR-only line endings throughout; -l of an absurd Frame Time: stays readable
tr '\n' '\r' < clip.bvh > cr.bvh
"$SISRZ" -q -f cr.bvh
"$UNSISRZ" -c cr.sisr > cr.out 2> "$T/err"
check "CR-only file: the lossy output has no LF at all" sh -c "[ -s cr.out ] && ! tr -d -c '\n' < cr.out | grep -q ."
"$UNSISRZ" --frames 5:9 -c cr.sisr > cr5.out 2> "$T/err"
check "... nor a frame range of it" sh -c "[ -s cr5.out ] && ! tr -d -c '\n' < cr5.out | grep -q ."
sed 's/^Frame Time:.*/Frame Time: 1e300/' clip.bvh > ft.bvh
"$SISRZ" -q -f ft.bvh
run "$SISRZ" -l ft.sisr
check "-l of Frame Time: 1e300: a short duration field" sh -c "[ $rc = 0 ] && sed -n 2p '$T/out' | awk '{ exit !(length(\$5) <= 10) }'"

# ------------------------------------------------------------ errors that say the right thing
# 13, 14. values too large for the bound: file:line:col and what to do
{ sed -n '1,/^Frame Time/p' clip.bvh; sed -n '/^Frame Time/,$p' clip.bvh | sed '1d' | sed '3s/^[^ ]*/999999999.5/'; } > big.bvh
run "$SISRZ" -c --max-error 1e-5 big.bvh
check "a value near 1e9 with a bound of 1e-5: big.bvh:LINE:COL, says use a coarser bound or --lossless" \
    sh -c "[ $rc = 1 ] && grep -qE 'big.bvh:[0-9]+:1: 999999999.5 is too large' '$T/err' && grep -q 'lossless' '$T/err' && ! grep -q 'internal error' '$T/err'"
{ sed -n '1,/^Frame Time/p' clip.bvh; sed -n '/^Frame Time/,$p' clip.bvh | sed '1d' | sed '3s/^[^ ]*/1500000000/'; } > big2.bvh
run "$SISRZ" -c --method sisr big2.bvh
check "--method sisr on a value of 1.5e9: file:line:col, not 'invalid parameter'" \
    sh -c "[ $rc = 1 ] && grep -qE 'big2.bvh:[0-9]+:1:' '$T/err' && ! grep -q 'invalid parameter' '$T/err'"
run "$SISRZ" -c --lossless big.bvh
check "... and --lossless codes it" rc_is 0

# 15. Frames: lines that are not counts say what they say
for v in -5 abc 10.0 12345678901234567890123; do
    sed "s/^Frames:.*/Frames: $v/" clip.bvh > fr.bvh
    run "$SISRZ" -c fr.bvh
    check "Frames: $v: the warning quotes it" sh -c "[ $rc = 2 ] && grep -q \"Frames: says '$v'\" '$T/err'"
done

# 17. a name a clip path cannot hold: skipped with a warning naming it, the others stored
mkdir -p tree/sub && cp clip.bvh tree/sub/ && cp clip.bvh 'tree/sub/back\slash.bvh'
run "$SISRZ" -r tree -o tree.sisr
check "-r with a backslash in a name: exit 2, names the file and why, the rest stored" \
    sh -c "[ $rc = 2 ] && grep -q 'back.slash.bvh: a clip path cannot hold a backslash' '$T/err' && '$SISRZ' -l tree.sisr | grep -q 'tree/sub/clip.bvh'"

# 18. messages that name the right thing
head -c 300 clip.bvh > bad.sisd
run "$SISRZ" -D bad.sisd clip.bvh
check "-D a file that is not a dictionary: says .sisd, not .sisr" sh -c "[ $rc = 1 ] && grep -q 'not a .sisd dictionary' '$T/err' && ! grep -q 'sisr file' '$T/err'"
cp clip.sisr renamed.bvh
run "$SISRZ" -c renamed.bvh
check "a .sisr renamed .bvh: says it is a .sisr file" sh -c "[ $rc = 1 ] && grep -q 'a .sisr file' '$T/err'"
if command -v iconv > /dev/null; then
    iconv -f UTF-8 -t UTF-16 clip.bvh > u16.bvh
    run "$SISRZ" -c u16.bvh
    check "UTF-16 BVH: says UTF-16" sh -c "[ $rc = 1 ] && grep -q 'UTF-16' '$T/err'"
else
    skip "UTF-16 BVH" "no iconv"
fi
{ cat clip.bvh; head -c 2048 /dev/zero; } > nulpad.bvh
{ cat clip.bvh; printf '\032'; } > ctrlz.bvh
for f in nulpad ctrlz; do
    "$SISRZ" -q -f --lossless "$f.bvh" -o "$f.sisr"; r1=$?
    "$UNSISRZ" -c "$f.sisr" > "$f.out" 2> "$T/err"; r2=$?
    check "$f: padding after the last frame: lossless byte for byte" sh -c "[ $r1$r2 = 00 ] && cmp -s $f.bvh $f.out"
    run "$SISRZ" -c "$f.bvh"
    check "$f: ... and lossy" rc_is 0
done
{ cat clip.bvh; printf '\0\0 1.0\n'; } > nulmid.bvh
run "$SISRZ" -c nulmid.bvh
check "NUL followed by data: still an error at its line" sh -c "[ $rc = 1 ] && grep -qE 'nulmid.bvh:[0-9]+:1: expected a number, found a NUL byte' '$T/err'"
# a skeleton of absurd size (an End Site 5e99 away, found by fuzz_roundtrip): the automatic
# position bound stays within what the format allows, so the file decodes
tiny_bvh tiny.bvh
sed 's/^\t\t\tOFFSET 0.00 5.00 0.00$/\t\t\tOFFSET 0 5e99 0/' tiny.bvh > huge.bvh
"$SISRZ" -q -f huge.bvh -o huge.sisr; r1=$?
"$UNSISRZ" -t huge.sisr 2> "$T/err"; r2=$?
check "an absurd OFFSET: compressed, and the file tests good (auto position bound capped)" \
    sh -c "grep -q 5e99 huge.bvh && [ $r1$r2 = 00 ]"
check "no temporary file left anywhere" no_temp_left
finish
