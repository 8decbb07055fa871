#!/bin/sh
# test_errors.sh - damaged and malformed inputs, several operands, directories, special
# files, option errors, warnings and exit codes, -h/-V.
. "$(dirname "$0")/lib/common.sh"

# --- -h, -V, unknown options
fresh opts
run "$SISRZ" -h
check "-h: exit 0" rc_is 0
check "-h: usage on stdout" out_has "usage"
check "-h: documents --max-error" out_has "--max-error"
check "-h: nothing on stderr" test ! -s "$T/err"
run "$SISRZ" --help
check "--help: exit 0" rc_is 0
run "$SISRZ" -V
check "-V: exit 0" rc_is 0
check "-V: 'sisrz X.Y.Z (format N)'" grep -qE '^sisrz [0-9]+\.[0-9]+\.[0-9]+ \(format [0-9]+\)$' "$T/out"
run "$UNSISRZ" --version
check "unsisrz --version" sh -c "[ $rc = 0 ] && grep -q '^sisrz ' '$T/out'"
run "$SISRZ" -x
check "unknown short option: exit 1" rc_is 1
check "unknown short option: usage on stderr" err_has "usage"
check "unknown short option: stdout empty" test ! -s "$T/out"
run "$SISRZ" --no-such-option
check "unknown long option: exit 1" rc_is 1
run "$SISRZ" --lossless=1
check "argument to a flag option: exit 1" rc_is 1
run "$SISRZ" -o
check "-o without argument: exit 1" rc_is 1

# --- invalid values: exit 1, nothing written
tiny_bvh a.bvh
for bad in "--max-error abc" "--max-error 0" "--max-error -1" "--max-error=nan" \
           "--max-pos-error x" "--block-frames 5" "--block-frames ten" "--method fastest" \
           "-d --memlimit 12X" "-d --memlimit 0" "-d --frames 5:2" "-d --frames x:" "--frames 1:2"; do
    # shellcheck disable=SC2086
    run "$SISRZ" $bad a.bvh
    check "invalid value '$bad': exit 1" sh -c "[ $rc = 1 ] && test ! -e a.sisr && test -s '$T/err'"
done
run "$SISRZ" --max-error=0.5 a.bvh
check "--max-error=0.5 accepted" sh -c "[ $rc = 0 ] && test -s a.sisr"
rm -f a.sisr
run "$SISRZ" -9 --block-frames 64 --method predictive a.bvh
check "-9 --block-frames 64 --method predictive accepted" sh -c "[ $rc = 0 ] && test -s a.sisr"
run "$SISRZ" -d --memlimit 64MiB -c a.sisr
check "--memlimit 64MiB accepted" rc_is 0
run "$SISRZ" -d --memlimit=1G -c a.sisr
check "--memlimit=1G accepted" rc_is 0

# --- -t on good, corrupted and truncated files
fresh damage
gen_bvh clip.bvh 600 1
"$SISRZ" --lossless clip.bvh 2>/dev/null
run "$SISRZ" -t clip.sisr
check "-t good file: exit 0" rc_is 0
check "-t good file: silent" sh -c "test ! -s '$T/err' && test ! -s '$T/out'"
run "$SISRZ" -tv clip.sisr
check "-tv good file: 'clip.sisr: OK'" err_has "clip.sisr: OK"
run "$UNSISRZ" -t clip.sisr
check "unsisrz -t good file" rc_is 0
cp clip.sisr bad.sisr
n=$(size_of bad.sisr)
flip_byte bad.sisr $((n / 2))
run "$SISRZ" -t bad.sisr
check "-t corrupted file: exit 1" rc_is 1
check "-t corrupted file: message says corrupt" err_has "corrupt"
check "-t corrupted file: message names the file" err_has "bad.sisr: "
run "$UNSISRZ" bad.sisr
check "unsisrz corrupted file: exit 1" rc_is 1
check "unsisrz corrupted file: no output left" sh -c "test ! -e bad.bvh" 
check "unsisrz corrupted file: no temporary left" no_temps .
head -c $((n / 2)) clip.sisr > short.sisr
run "$UNSISRZ" short.sisr
check "truncated .sisr: exit 1" rc_is 1
check "truncated .sisr: message says truncated" err_has "truncated"
check "truncated .sisr: no output file left" test ! -e short.bvh
check "truncated .sisr: no temporary left" no_temps .
{ cat clip.sisr; printf 'x'; } > long.sisr
run "$UNSISRZ" -c long.sisr
check "byte appended after the END section: exit 1" rc_is 1
check "byte appended after the END section: says corrupt, trailing" err_has "1 byte after the end"
run "$SISRZ" -t short.sisr
check "-t truncated .sisr: exit 1" rc_is 1
printf 'GARBAGE GARBAGE GARBAGE GARBAGE\n' > notsisr.sisr
run "$UNSISRZ" notsisr.sisr
check "not a .sisr file: exit 1" sh -c "[ $rc = 1 ] && test ! -e notsisr.bvh"
: > empty.sisr
run "$UNSISRZ" empty.sisr
check "empty .sisr: exit 1, no output" sh -c "[ $rc = 1 ] && test ! -e empty.bvh"
run "$UNSISRZ" -c short.sisr
check "truncated .sisr with -c: exit 1" rc_is 1

# --- malformed BVH
fresh malformed
printf 'HELLO WORLD\n1 2 3\n' > bad.bvh
cp bad.bvh bad.orig
run "$SISRZ" bad.bvh
check "malformed BVH: exit 1" rc_is 1
check "malformed BVH: 'bad.bvh:LINE:COL: ... expected'" err_has_re "^sisrz: bad\.bvh:[0-9]+:[0-9]+: .*expected"
check "malformed BVH: no .sisr left" test ! -e bad.sisr
check "malformed BVH: no temporary left" no_temps .
check "malformed BVH: input kept" cmp -s bad.bvh bad.orig
cat > cut.bvh <<'BVH'
HIERARCHY
ROOT Hips
{
	OFFSET 0 0
}
BVH
run "$SISRZ" cut.bvh
check "malformed hierarchy (OFFSET with 2 values): exit 1" rc_is 1
check "malformed hierarchy: 'cut.bvh:LINE:COL:' message" err_has_re "cut\.bvh:[0-9]+:[0-9]+: "
check "malformed hierarchy: no .sisr left" test ! -e cut.sisr
runin bad.bvh "$SISRZ"
check "malformed BVH on stdin: exit 1, named (stdin)" sh -c "[ $rc = 1 ] && grep -q '(stdin)' '$T/err'"

# --- library warnings: exit 2, silenced by -q
cat > frames.bvh <<'BVH'
HIERARCHY
ROOT Hips
{
	OFFSET 0 0 0
	CHANNELS 3 Zrotation Xrotation Yrotation
	End Site
	{
		OFFSET 0 1 0
	}
}
MOTION
Frames: 5
Frame Time: 0.04
1 2 3
4 5 6
7 8 9
BVH
run "$SISRZ" frames.bvh
check "Frames: mismatch: warning, exit 2" rc_is 2
check "Frames: mismatch: 'frames.bvh: warning:'" err_has "sisrz: frames.bvh: warning: "
check "Frames: mismatch: output written anyway" test -s frames.sisr
run "$SISRZ" -q -f frames.bvh
check "-q: warning not printed" test ! -s "$T/err"
check "-q: exit status still 2" rc_is 2

# --- several operands, a missing one
fresh several
tiny_bvh a.bvh
tiny_bvh b.bvh
run "$SISRZ" a.bvh nosuch.bvh b.bvh
check "missing file among several: exit 1" rc_is 1
check "missing file among several: message" err_has "sisrz: nosuch.bvh: No such file or directory"
check "missing file among several: the others processed" test -s a.sisr -a -s b.sisr
rm -f a.sisr b.sisr
run "$SISRZ" a.bvh a.bvh.sisr-not-there b.bvh -q
check "missing file with -q: still reported, exit 1" sh -c "[ $rc = 1 ] && test -s '$T/err'"

# --- directories, -r
fresh dirs
mkdir -p tree/sub/deeper tree/empty
tiny_bvh tree/a.bvh
tiny_bvh tree/sub/b.BVH
tiny_bvh tree/sub/deeper/c.bvh
echo "not motion" > tree/sub/notes.txt
run "$SISRZ" tree
check "directory without -r: exit 2" rc_is 2
check "directory without -r: 'is a directory -- ignored'" err_has "tree: is a directory -- ignored"
check "directory without -r: nothing written" test ! -e tree/a.sisr
tiny_bvh top.bvh
run "$SISRZ" tree top.bvh
check "directory and a file: the file processed, exit 2" sh -c "[ $rc = 2 ] && test -s top.sisr"
run "$SISRZ" -r tree
check "-r: exit 0" rc_is 0
check "-r: every .bvh compressed" test -s tree/a.sisr -a -s tree/sub/b.sisr -a -s tree/sub/deeper/c.sisr
check "-r: other files left alone" test ! -e tree/sub/notes.txt.sisr -a ! -e tree/sub/notes.sisr
check "-r: inputs kept" test -e tree/a.bvh -a -e tree/sub/deeper/c.bvh
rm tree/a.bvh tree/sub/b.BVH tree/sub/deeper/c.bvh
run "$UNSISRZ" -r tree
check "unsisrz -r: exit 0" rc_is 0
check "unsisrz -r: every .sisr decompressed" test -s tree/a.bvh -a -s tree/sub/b.bvh -a -s tree/sub/deeper/c.bvh
run "$SISRZ" -t -r tree
check "-t -r tree" rc_is 0
run "$UNSISRZ" -o x.bvh -r tree
check "unsisrz -o with -r refused" rc_is 1

# --- symbolic links, special files
fresh special
tiny_bvh real.bvh
ln -s real.bvh link.bvh
run "$SISRZ" link.bvh
check "symbolic link: exit 1" rc_is 1
check "symbolic link: 'is a symbolic link -- ignored'" err_has "link.bvh: is a symbolic link -- ignored"
check "symbolic link: nothing written" test ! -e link.sisr
run "$SISRZ" -f link.bvh
check "symbolic link with -f: followed" sh -c "[ $rc = 0 ] && test -s link.sisr && test -e real.bvh"
ln -s nowhere.bvh dangling.bvh
run "$SISRZ" -f dangling.bvh
check "dangling symbolic link with -f: exit 1" rc_is 1
if have mkfifo && mkfifo fifo.bvh 2>/dev/null; then
    if have timeout; then TO="timeout 10"; else TO=; fi
    run $TO "$SISRZ" fifo.bvh
    check "fifo without -f: refused (warning, exit 2)" sh -c "[ $rc = 2 ] && grep -qi 'not a regular file' '$T/err' && test ! -e fifo.sisr"
    (tiny_bvh fifo.bvh) &
    run $TO "$SISRZ" -c fifo.bvh
    wait
    check "fifo with -c: read" sh -c "[ $rc = 0 ] && test -s '$T/out'"
else
    skip "fifo" "mkfifo not available"
fi

# --- write errors on stdout (no file to remove, but exit 1 and a message)
fresh full
gen_bvh big.bvh 2000 1
if [ -w /dev/full ]; then
    "$SISRZ" --lossless -c big.bvh > /dev/full 2> "$T/err"
    rc=$?
    check "-c to a full device: exit 1" rc_is 1
    check "-c to a full device: message" err_has "No space left on device"
    "$SISRZ" --lossless -c big.bvh > big.sisr 2>/dev/null
    "$UNSISRZ" -c big.sisr > /dev/full 2> "$T/err"
    rc=$?
    check "unsisrz -c to a full device: exit 1" rc_is 1
else
    skip "-c to a full device" "/dev/full not available"
fi

finish
