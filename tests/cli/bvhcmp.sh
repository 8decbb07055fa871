#!/usr/bin/env bash
# bvhcmp.sh - the error checker itself: bounds just above/below, counts, skeleton, wrap, errors.
# Environment (from tests/run.sh): BVHCMP, SISR_TMP.
set -u
bvhcmp=${BVHCMP:-build/bvhcmp}
tmp=${SISR_TMP:-$(mktemp -d)}

# expect STATUS NAME COMMAND...: the command must exit with STATUS
expect() {
    local want=$1 name=$2 rc
    shift 2
    "$@" >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -eq "$want" ]; then
        echo "PASS bvhcmp $name"
    else
        echo "FAIL bvhcmp $name (exit $rc, expected $want): $(head -n 2 "$tmp/err" | tr '\n' ' ')"
    fi
}
# check NAME PATTERN: the last command's stdout matches the extended regexp
check_out() {
    if grep -q -E "$2" "$tmp/out"; then
        echo "PASS bvhcmp $1"
    else
        echo "FAIL bvhcmp $1: output '$(cat "$tmp/out")' does not match '$2'"
    fi
}

# make_bvh FILE ROOT_X LEG_Z [FRAMES_LINE] [EXTRA_FRAME]: 2 frames, 9 channels
make_bvh() {
    cat >"$1" <<BVH
HIERARCHY
ROOT Hips
{
	OFFSET 0.0 0.0 0.0
	CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
	JOINT Left Leg
	{
		OFFSET 5.0 -40.0 0.0
		CHANNELS 3 Zrotation Xrotation Yrotation
		End Site
		{
			OFFSET 0.0 -40.0 0.0
		}
	}
}
MOTION
${4:-Frames: 2}
Frame Time: 0.0083333
1.0 90.0 -3.0 10.25 -20.0 179.9 0.0 0.0 0.0
$2 91.0 -2.0 11.0 -21.0 -179.5 1.0 2.0 $3
${5:-}
BVH
}

a=$tmp/a.bvh
make_bvh "$a" 1.0 3.0
expect 0 "identical files" "$bvhcmp" --max-rot 0 --max-pos 0 --same-skeleton "$a" "$a"
check_out "identical: zero error, counts" '^frames=2 channels=9 max_rot=0 mean_rot=0 max_pos=0 mean_pos=0 worst=[0-9]+:[0-9]+ max_rot_wrapped=0 max_fk=0 worst_fk=0:0$'

# rotation difference of exactly 0.5 degrees (3.0 -> 3.5, exact in binary)
make_bvh "$tmp/rot.bvh" 1.0 3.5
expect 1 "rotation 0.5 > bound 0.4999 fails" "$bvhcmp" --max-rot 0.4999 "$a" "$tmp/rot.bvh"
grep -q 'frame 1 channel 8 (Left Leg.Yrotation)' "$tmp/err" &&
    echo "PASS bvhcmp names the offending frame/channel" ||
    echo "FAIL bvhcmp names the offending frame/channel: $(cat "$tmp/err")"
expect 0 "rotation 0.5 < bound 0.5001 passes" "$bvhcmp" --max-rot 0.5001 "$a" "$tmp/rot.bvh"
check_out "rotation error reported" 'max_rot=0\.5 mean_rot=0\.0416667 max_pos=0 .*worst=1:8 '
expect 0 "rotation bound does not apply to positions" "$bvhcmp" --max-pos 0 "$a" "$tmp/rot.bvh"

# position difference of 0.25 (1.0 -> 1.25)
make_bvh "$tmp/pos.bvh" 1.25 3.0
expect 1 "position 0.25 > bound 0.2499 fails" "$bvhcmp" --max-pos 0.2499 "$a" "$tmp/pos.bvh"
expect 0 "position 0.25 < bound 0.2501 passes" "$bvhcmp" --max-pos=0.2501 --max-rot 0 "$a" "$tmp/pos.bvh"
check_out "position error reported" 'max_pos=0\.25 mean_pos=0\.0416667 '

# the same angle written on the other side of +-180 (179.9 = -180.1): plain error 360, wrapped 0
sed 's/^1.0 90.0 -3.0 10.25 -20.0 179.9/1.0 90.0 -3.0 10.25 -20.0 -180.1/' "$a" >"$tmp/wrap.bvh"
expect 1 "a 360-degree jump is an error" "$bvhcmp" --max-rot 1 "$a" "$tmp/wrap.bvh"
check_out "plain error across +-180" 'max_rot=360 '
w=$(sed -n 's/.*max_rot_wrapped=\([^ ]*\).*/\1/p' "$tmp/out")
awk -v w="$w" 'BEGIN { exit !(w != "" && w < 1e-9) }' &&
    echo "PASS bvhcmp wrapped error reported" ||
    echo "FAIL bvhcmp wrapped error reported: max_rot_wrapped='$w'"

# counts
make_bvh "$tmp/more.bvh" 1.0 3.0 "Frames: 3" "1 2 3 4 5 6 7 8 9"
expect 1 "frame count differs" "$bvhcmp" "$a" "$tmp/more.bvh"
make_bvh "$tmp/short.bvh" 1.0 3.0 "Frames: 2" "1 2 3"
expect 2 "partial frame is a parse error" "$bvhcmp" "$a" "$tmp/short.bvh"
make_bvh "$tmp/decl.bvh" 1.0 3.0 "Frames: 5"
expect 1 "decoded Frames: line disagrees with its data" "$bvhcmp" "$a" "$tmp/decl.bvh"
expect 0 "Frames: copied from the original (lossless)" "$bvhcmp" "$tmp/decl.bvh" "$tmp/decl.bvh"
sed 's/Zposition Zrotation/Zrotation Zposition/' "$a" >"$tmp/kinds.bvh"
expect 1 "channel kinds differ" "$bvhcmp" "$a" "$tmp/kinds.bvh"

# --same-skeleton
sed 's/OFFSET 5.0 -40.0 0.0/OFFSET 5.5 -40.0 0.0/' "$a" >"$tmp/skel.bvh"
expect 0 "other skeleton without --same-skeleton" "$bvhcmp" "$a" "$tmp/skel.bvh"
expect 1 "other skeleton with --same-skeleton" "$bvhcmp" --same-skeleton "$a" "$tmp/skel.bvh"
{ printf '\357\273\277'; cat "$a"; } >"$tmp/bom.bvh"
expect 0 "a BOM is not a skeleton difference" "$bvhcmp" --same-skeleton "$tmp/bom.bvh" "$a"
sed 's/^Frame Time: 0.0083333/Frame Time: 0.008333/' "$a" >"$tmp/ft.bvh"
expect 0 "Frame Time is after the MOTION line" "$bvhcmp" --same-skeleton "$a" "$tmp/ft.bvh"

# errors
expect 2 "no arguments" "$bvhcmp"
expect 2 "unknown option" "$bvhcmp" --bogus "$a" "$a"
expect 2 "bad bound" "$bvhcmp" --max-rot x "$a" "$a"
expect 2 "missing file" "$bvhcmp" "$a" "$tmp/does-not-exist.bvh"
sed 's/^1.0 90.0 -3.0/1.0 9x.0 -3.0/' "$a" >"$tmp/bad.bvh"
expect 2 "bad number" "$bvhcmp" "$a" "$tmp/bad.bvh"
sed 's/^1.0 90.0 -3.0/1.0 90.0-3.0/' "$a" >"$tmp/glued.bvh"
expect 2 "numbers without a separator" "$bvhcmp" "$a" "$tmp/glued.bvh"
printf 'not a bvh\n' >"$tmp/junk.bvh"
expect 2 "not a BVH file" "$bvhcmp" "$a" "$tmp/junk.bvh"

# --max-fk: world positions by forward kinematics.  A chain root -> joint (offset 0 10 0) ->
# End Site (offset 0 5 0); turning the root by 90 degrees about Z moves the joint from
# (0,10,0) to (-10,0,0) (distance 10 sqrt 2) and the End Site from (0,15,0) to (-15,0,0)
# (15 sqrt 2 = 21.21); turning the joint alone by 90 about Z moves only the End Site, by
# 5 sqrt 2 = 7.07.
fkchain() { # fkchain ROOT_Z JOINT_Z
    printf 'HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n'
    printf ' JOINT j\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 5 0\n  }\n }\n}\n'
    printf 'MOTION\nFrames: 1\nFrame Time: 0.0333\n0 0 0 %s 0 0 %s 0 0\n' "$1" "$2"
}
fkchain 0 0 >"$tmp/fk0.bvh"
fkchain 90 0 >"$tmp/fk_root.bvh"
fkchain 0 90 >"$tmp/fk_joint.bvh"
out=$("$bvhcmp" "$tmp/fk0.bvh" "$tmp/fk_root.bvh" | sed 's/.*max_fk=\([^ ]*\) worst_fk=\(.*\)/\1 \2/')
if [ "$out" = "21.2132 0:2" ]; then echo "PASS bvhcmp max_fk: the root turned 90 degrees moves the End Site 15 sqrt 2"; else echo "FAIL bvhcmp max_fk root: got $out"; fi
out=$("$bvhcmp" "$tmp/fk0.bvh" "$tmp/fk_joint.bvh" | sed 's/.*max_fk=\([^ ]*\) worst_fk=\(.*\)/\1 \2/')
if [ "$out" = "7.07107 0:2" ]; then echo "PASS bvhcmp max_fk: the joint turned moves only its End Site, 5 sqrt 2"; else echo "FAIL bvhcmp max_fk joint: got $out"; fi
expect 1 "--max-fk 7 refuses a 7.07 move" "$bvhcmp" --max-fk 7 "$tmp/fk0.bvh" "$tmp/fk_joint.bvh"
expect 0 "--max-fk 7.1 accepts it" "$bvhcmp" --max-fk 7.1 "$tmp/fk0.bvh" "$tmp/fk_joint.bvh"
sed 's/^0 0 0 0 0 0 0 0 0$/0 2 0 0 0 0 0 0 0/' "$tmp/fk0.bvh" >"$tmp/fk_pos.bvh"
out=$("$bvhcmp" "$tmp/fk0.bvh" "$tmp/fk_pos.bvh" | sed 's/.*max_fk=\([^ ]*\) .*/\1/')
if [ "$out" = "2" ]; then echo "PASS bvhcmp max_fk: a root position channel moves every point by its value"; else echo "FAIL bvhcmp max_fk position: got $out"; fi
