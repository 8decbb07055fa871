#!/bin/sh
# test_files.sh - output names, keeping/removing the input, stdout/stdin, -o, overwriting,
# metadata, argv[0] dispatch.
. "$(dirname "$0")/lib/common.sh"

# --- default name and suffix; input kept
fresh names
tiny_bvh clip.bvh
cp clip.bvh orig.bvh
run "$SISRZ" clip.bvh
check "compress exit 0" rc_is 0
check "compress writes clip.sisr" test -s clip.sisr
check "compress keeps the input" cmp -s clip.bvh orig.bvh
check "compress is silent" test ! -s "$T/err"
check "no temporary left after compress" no_temps .
run "$SISRZ" -v -f clip.bvh
check "-v: 'clip.bvh: N -> M bytes (R:1), clip.sisr'" grep -qE '^clip\.bvh: [0-9]+ -> [0-9]+ bytes \([0-9]+\.[0-9]{2}:1\), clip\.sisr$' "$T/err"
rm clip.bvh
run "$UNSISRZ" clip.sisr
check "unsisrz exit 0" rc_is 0
check "unsisrz writes clip.bvh" test -s clip.bvh
check "unsisrz keeps the input" test -s clip.sisr

cp orig.bvh UPPER.BVH
run "$SISRZ" UPPER.BVH
check "suffix .BVH replaced (case-insensitive)" test -s UPPER.sisr -a ! -e UPPER.BVH.sisr
cp orig.bvh noext
run "$SISRZ" noext
check "name without .bvh gets .sisr appended" test -s noext.sisr
cp orig.bvh x.bvh
run "$SISRZ" -S .mz x.bvh
check "-S .mz suffix" test -s x.mz -a ! -e x.sisr
rm x.bvh
run "$UNSISRZ" -S .mz x.mz
check "-S .mz on decompression strips it" sh -c "[ $rc = 0 ] && test -s x.bvh"

# --- already compressed / unknown suffix
cp clip.sisr again.sisr
run "$SISRZ" again.sisr
check "compressing a .sisr: exit 2" rc_is 2
check "compressing a .sisr: 'already has .sisr suffix -- unchanged'" err_has "already has .sisr suffix -- unchanged"
check "compressing a .sisr: no again.sisr.sisr" test ! -e again.sisr.sisr
cp clip.sisr data.xyz
run "$UNSISRZ" data.xyz
check "unknown suffix: exit 2" rc_is 2
check "unknown suffix: message" err_has "data.xyz: unknown suffix -- ignored"
check "unknown suffix: nothing written" test ! -e data.bvh -a ! -e data.xyz.bvh
run "$UNSISRZ" -c data.xyz
check "unknown suffix with -c decodes: exit 0" rc_is 0
check "unknown suffix with -c decodes the data" out_has HIERARCHY

# --- -c, stdin/stdout, -
fresh stdio
tiny_bvh a.bvh
run "$SISRZ" -c a.bvh
check "-c exit 0" rc_is 0
check "-c writes to stdout" test -s "$T/out"
check "-c creates no file" test ! -e a.sisr
cp "$T/out" a_c.sisr
runin a.bvh "$SISRZ"
check "stdin to stdout: exit 0" rc_is 0
cp "$T/out" s.sisr
runin s.sisr "$UNSISRZ"
check "stdin to stdout decompression: exit 0" rc_is 0
cp "$T/out" s.bvh
runin a.bvh "$SISRZ" --lossless -
cp "$T/out" sl.sisr
runin sl.sisr "$UNSISRZ" -
check "'-' operand, lossless round trip through pipes is exact" cmp -s "$T/out" a.bvh
"$SISRZ" --lossless -c a.bvh 2>"$T/err" | "$UNSISRZ" -c 2>>"$T/err" > pipe.bvh
check "sisrz -c | unsisrz -c, lossless, cmp" cmp -s pipe.bvh a.bvh
run "$SISRZ" -dc a_c.sisr
check "-dc (combined options) exit 0" rc_is 0
check "-dc output is BVH" out_has "HIERARCHY"

# --- -o
fresh outopt
tiny_bvh a.bvh
tiny_bvh b.bvh
run "$SISRZ" -o named.out a.bvh
check "-o FILE: exit 0" rc_is 0
check "-o FILE: writes FILE" test -s named.out
check "-o FILE: no default name" test ! -e a.sisr
run "$UNSISRZ" -o back.txt named.out
check "unsisrz -o FILE" sh -c "[ $rc = 0 ] && test -s back.txt"
run "$SISRZ" -o both.sisr a.bvh b.bvh
check "-o with two inputs: one archive" sh -c "[ $rc = 0 ] && test -s both.sisr -a ! -e a.sisr -a ! -e b.sisr"
run "$UNSISRZ" -o both.bvh both.sisr a.sisr
check "unsisrz -o with two inputs: exit 1" rc_is 1
check "unsisrz -o with two inputs: message" err_has "-o can only be used with one input file"
runin a.bvh "$SISRZ" -o fromstdin.sisr
check "stdin with -o FILE" sh -c "[ $rc = 0 ] && test -s fromstdin.sisr"

# --- existing output: refused without -f, untouched; replaced with -f
fresh exist
tiny_bvh a.bvh
echo precious > a.sisr
run "$SISRZ" a.bvh
check "existing output: exit 1" rc_is 1
check "existing output: 'already exists; not overwritten'" err_has "a.sisr: already exists; not overwritten"
check "existing output left untouched" sh -c 'test "$(cat a.sisr)" = precious'
check "existing output: no temporary left" no_temps .
run "$SISRZ" -f a.bvh
check "-f replaces: exit 0" rc_is 0
check "-f replaces the old file" sh -c '! grep -q precious a.sisr && test -s a.sisr'
run "$SISRZ" -t a.sisr
check "-f replacement is a valid .sisr" rc_is 0
cp a.bvh a.bvh.keep
run "$UNSISRZ" a.sisr
check "unsisrz, existing output: exit 1" rc_is 1
check "unsisrz, existing output: message" err_has "a.bvh: already exists; not overwritten"
check "unsisrz, existing output untouched" cmp -s a.bvh a.bvh.keep

# --- --rm
fresh rm
tiny_bvh a.bvh
run "$SISRZ" --rm a.bvh
check "--rm: exit 0" rc_is 0
check "--rm removes the input after success" test ! -e a.bvh -a -s a.sisr
run "$SISRZ" -t a.sisr
check "--rm output is valid" rc_is 0
run "$UNSISRZ" --rm a.sisr
check "unsisrz --rm removes the .sisr" sh -c "[ $rc = 0 ] && test ! -e a.sisr -a -s a.bvh"
printf 'this is not a BVH file\n' > bad.bvh
run "$SISRZ" --rm bad.bvh
check "--rm on a failing input: exit 1 and input kept" sh -c "[ $rc = 1 ] && test -s bad.bvh -a ! -e bad.sisr"
tiny_bvh c.bvh
echo precious > c.sisr
run "$SISRZ" --rm c.bvh
check "--rm with existing output refused: input kept" sh -c "[ $rc = 1 ] && test -s c.bvh"
tiny_bvh d.bvh
ln d.bvh d_link.bvh
run "$SISRZ" --rm d.bvh
check "--rm on a hard-linked input: exit 2" rc_is 2
check "--rm on a hard-linked input: 'other link' warning" err_has "other link"
check "--rm on a hard-linked input: not removed" test -e d.bvh -a -s d.sisr
tiny_bvh e.bvh
run "$SISRZ" --rm -c e.bvh
check "--rm with -c keeps the input" sh -c "[ $rc = 0 ] && test -e e.bvh"
tiny_bvh k.bvh
run "$SISRZ" -k k.bvh
check "-k accepted, input kept" sh -c "[ $rc = 0 ] && test -e k.bvh -a -s k.sisr"

# --- mode and times copied
fresh meta
tiny_bvh m.bvh
chmod 640 m.bvh
touch -d '2020-01-02 03:04:05' m.bvh
run "$SISRZ" m.bvh
check "compress copies mode and mtime" sh -c 'test "$(stat -c "%a %Y" m.bvh)" = "$(stat -c "%a %Y" m.sisr)"'
chmod 604 m.sisr
touch -d '2019-05-06 07:08:09' m.sisr
rm m.bvh
run "$UNSISRZ" m.sisr
check "decompress copies mode and mtime" sh -c 'test "$(stat -c "%a %Y" m.sisr)" = "$(stat -c "%a %Y" m.bvh)"'

# --- argv[0], --, -z
fresh argv0
tiny_bvh a.bvh
"$SISRZ" a.bvh
rm a.bvh
ln -s "$SISRZ" unsisrz-alias
run ./unsisrz-alias a.sisr
check "a name starting with unsisrz decompresses" sh -c "[ $rc = 0 ] && test -s a.bvh"
rm -f a.bvh
run "$SISRZ" -d a.sisr
check "sisrz -d decompresses" sh -c "[ $rc = 0 ] && test -s a.bvh"
rm -f a.sisr
run "$UNSISRZ" -z a.bvh
check "unsisrz -z compresses" sh -c "[ $rc = 0 ] && test -s a.sisr"
tiny_bvh ./-v.bvh
run "$SISRZ" -- -v.bvh
check "-- ends options (file named -v.bvh)" sh -c "[ $rc = 0 ] && test -s ./-v.sisr"

finish
