#!/bin/sh
# test_hostile.sh - hostile inputs get clean errors in bounded memory and time:
#   - BVH: a 1 GB line, numbers of 10 000 digits, 10 000 levels of nesting, a huge channel
#     count, a header claiming 10^12 frames;
#   - .sisr: a file whose header asks for more memory than the limit is refused before the
#     decoder allocates (--memlimit, and the default 512 MiB).
# Each run is limited to 1 GiB of address space (ulimit -v; not under the sanitizer builds,
# which reserve far more) and 60 s: a run that tries to allocate gigabytes fails the check.
. "$(dirname "$0")/lib/common.sh"

fresh hostile
limit() { # limit CMD...: run with the memory and time bounds, stdout/stderr to files
    if [ -z "${SISR_SANITIZED:-}" ]; then
        ( ulimit -v 1048576; exec timeout 60 "$@" ) > "$T/out" 2> "$T/err"
    else
        timeout 120 "$@" > "$T/out" 2> "$T/err"
    fi
    rc=$?
}
says() { grep -q "$1" "$T/err"; }
head_bvh() { printf 'HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Zrotation Xrotation Yrotation\n\tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n'; }

# a 1 GB line (streamed: the reader must stop at its token limit, not buffer the line)
limit sh -c "{ printf 'HIERARCHY\nROOT a\n{\n\tOFFSET '; head -c 1000000000 /dev/zero | tr '\\\\0' '1'; } | \"$SISRZ\" -c > /dev/null"
check "a 1 GB line: exit 1, file:line:col error, within 1 GiB and 60 s" sh -c "[ $rc = 1 ] && grep -q 'stdin.*:4:' '$T/err'"

# numbers of 10 000 digits in the motion
{ head_bvh; awk 'BEGIN { s = ""; for (i = 0; i < 10000; i++) s = s "9"; print s " 0 0"; print "0 0 0" }'; } > digits.bvh
limit "$SISRZ" -c digits.bvh
check "10 000-digit number: a clean error (exit 1, digits.bvh:14:)" sh -c "[ $rc = 1 ] && grep -q 'digits.bvh:14:' '$T/err'"
{ head_bvh; awk 'BEGIN { s = "0."; for (i = 0; i < 10000; i++) s = s "1"; print s " 0 0"; print "0 0 0" }'; } > digits2.bvh
limit "$SISRZ" -c digits2.bvh
check "0.111... with 10 000 digits: clean (exit 0 or 1, no crash)" sh -c "[ $rc = 0 ] || [ $rc = 1 ]"

# 10 000 levels of nesting
awk 'BEGIN { print "HIERARCHY"; print "ROOT r"; print "{"; print "OFFSET 0 0 0"; print "CHANNELS 1 Zrotation";
    for (i = 0; i < 10000; i++) { print "JOINT j" i; print "{"; print "OFFSET 0 1 0"; print "CHANNELS 1 Zrotation" }
    for (i = 0; i < 10001; i++) print "}"; print "MOTION"; print "Frames: 0"; print "Frame Time: 0.01" }' > deep.bvh
limit "$SISRZ" -c deep.bvh
check "10 000 levels of nesting: exit 1, 'nested deeper'" sh -c "[ $rc = 1 ] && grep -q 'nested deeper' '$T/err'"

# a huge channel count
printf 'HIERARCHY\nROOT a\n{\n\tOFFSET 0 0 0\n\tCHANNELS 4000000000 Xposition\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0\n' > chans.bvh
limit "$SISRZ" -c chans.bvh
check "CHANNELS 4000000000: exit 1, chans.bvh:5:" sh -c "[ $rc = 1 ] && grep -q 'chans.bvh:5:' '$T/err'"

# a header claiming 10^12 frames, with two
{ head_bvh | sed 's/^Frames: 2/Frames: 1000000000000/'; echo "1 2 3"; echo "4 5 6"; } > frames.bvh
limit "$SISRZ" -c frames.bvh
check "Frames: 10^12 with 2 frames: compressed (warning, exit 2), within 1 GiB" sh -c "[ $rc = 2 ] && grep -q 'Frames:' '$T/err'"

# .sisr asking for more memory than the limit: a 4096-frame block of 132 channels needs
# about 52 MiB; with --memlimit 16MiB it is refused before any allocation of that size
if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -f "$SISR_CORPUS_DIR/cmu_daz/13_18.bvh" ]; then
    "$SISRZ" -c "$SISR_CORPUS_DIR/cmu_daz/13_18.bvh" > big.sisr 2> /dev/null
    limit "$UNSISRZ" --memlimit 16MiB -c big.sisr
    check "--memlimit 16MiB: refused before decoding (exit 1, 'memory than the limit')" sh -c "[ $rc = 1 ] && grep -q 'memory than the limit' '$T/err' && [ ! -s '$T/out' ]"
    # --block-frames 65536 on 132 channels would need 830 MiB a block: the encoder cuts the
    # blocks to what the default 512 MiB takes, so its own default decoder reads the file
    "$SISRZ" --block-frames 65536 -c "$SISR_CORPUS_DIR/cmu_daz/13_18.bvh" > huge.sisr 2> /dev/null
    limit "$UNSISRZ" -c huge.sisr
    check "--block-frames 65536 on 132 channels: blocks cut to the default memory limit, decodes with defaults" sh -c "[ $rc = 0 ] && [ -s '$T/out' ]"
    limit "$UNSISRZ" --memlimit 32MiB -c huge.sisr
    check "... and a smaller --memlimit still refuses it before any output" sh -c "[ $rc = 1 ] && grep -q 'memory than the limit' '$T/err' && [ ! -s '$T/out' ]"
else
    skip ".sisr memory limit" "SISR_CORPUS_DIR not set"
fi
finish
