# common.sh - helpers sourced by tests/cli/test_*.sh (POSIX sh).
#
# Environment (set by tests/run.sh; defaults for running a script by hand from the repo):
#   SISRZ, UNSISRZ   the binaries (default: ./sisrz and ./unsisrz at the top of the repo)
#   BVHCMP           independent checker: bvhcmp [--max-rot E] [--max-pos P] ORIG DECODED
#   SISR_TMP         a fresh directory for this script (default: mktemp -d, removed at exit)
#   SISR_CORPUS_DIR  unpacked real clips (optional)
#
# Every check prints exactly one line: "PASS name", "FAIL name: detail" or "SKIP name: why",
# and never stops the script.  The script exits 1 if any check failed.

TOP=$(cd "$(dirname "$0")/../.." && pwd)
: "${SISRZ:=$TOP/sisrz}"
: "${UNSISRZ:=$TOP/unsisrz}"
if [ -z "${BVHCMP:-}" ] && [ -x "$TOP/build/bvhcmp" ]; then
    BVHCMP=$TOP/build/bvhcmp
fi
# AT_EXIT: shell commands run when the script ends (scripts append to it).
AT_EXIT=
OWN_TMP=
if [ -z "${SISR_TMP:-}" ]; then
    SISR_TMP=$(mktemp -d "${TMPDIR:-/tmp}/sisr-cli.XXXXXX") || exit 1
    OWN_TMP=$SISR_TMP
fi
_on_exit() {
    eval "$AT_EXIT"
    if [ -n "$OWN_TMP" ]; then rm -rf "$OWN_TMP"; fi
}
trap _on_exit EXIT
T=$SISR_TMP
FAILED=0

pass() { echo "PASS $1"; }
fail() { echo "FAIL $1: $2"; FAILED=1; }
skip() { echo "SKIP $1: $2"; }
finish() { exit "$FAILED"; }

# check NAME CONDITION-COMMAND... : PASS if the command succeeds, else FAIL with the last
# captured stderr (file $T/err) as detail.
check() {
    _name=$1; shift
    if "$@"; then pass "$_name"; else fail "$_name" "$(detail)"; fi
}

# detail: what the last run printed on stderr, one line, shortened.
detail() {
    if [ -s "$T/err" ]; then
        printf 'rc=%s stderr: %s' "${rc:-?}" "$(tr '\n' '|' < "$T/err" | cut -c1-300)"
    else
        printf 'rc=%s' "${rc:-?}"
    fi
}

# run CMD...: run with stdout in $T/out, stderr in $T/err, exit status in $rc.
run() {
    "$@" > "$T/out" 2> "$T/err"
    rc=$?
}

# runin FILE CMD...: same, with stdin from FILE.
runin() {
    _in=$1; shift
    "$@" < "$_in" > "$T/out" 2> "$T/err"
    rc=$?
}

rc_is() { [ "$rc" = "$1" ]; }
err_has() { grep -qi -- "$1" "$T/err"; }
err_has_re() { grep -qiE -- "$1" "$T/err"; }
out_has() { grep -qi -- "$1" "$T/out"; }

# no_temps DIR: no temporary (".NAME.XXXXXX") file is left in DIR.
no_temps() {
    [ -z "$(ls -A "$1" | grep -E '^\..+\.[A-Za-z0-9]{6}$')" ]
}

# fresh NAME: an empty directory $T/NAME, and cd into it.
fresh() {
    rm -rf "${T:?}/$1"
    mkdir -p "$T/$1" && cd "$T/$1" || exit 1
}

size_of() { wc -c < "$1" | tr -d ' '; }

# A tiny clip (2 joints, 1 End Site, 9 channels, 3 frames at 30 fps).
tiny_bvh() {
    cat > "$1" <<'BVH'
HIERARCHY
ROOT Hips
{
	OFFSET 0.00 0.00 0.00
	CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
	JOINT Spine
	{
		OFFSET 0.00 5.00 0.00
		CHANNELS 3 Zrotation Xrotation Yrotation
		End Site
		{
			OFFSET 0.00 5.00 0.00
		}
	}
}
MOTION
Frames: 3
Frame Time: 0.0333333
0.00 90.00 0.00 0.00 0.00 0.00 1.00 2.00 3.00
0.10 90.10 0.00 1.00 0.50 0.00 1.50 2.00 3.00
0.20 90.20 0.00 2.00 1.00 0.00 2.00 2.00 3.00
BVH
}

# gen_bvh FILE FRAMES [NOISE]: a smooth synthetic clip (5 joints, 18 channels, 120 fps)
# with FRAMES frames; NOISE=1 adds pseudo-random jitter (harder to compress).
gen_bvh() {
    _f=$1 _n=$2 _noise=${3:-0}
    cat > "$_f" <<'BVH'
HIERARCHY
ROOT Hips
{
	OFFSET 0.000000 90.000000 0.000000
	CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
	JOINT Spine
	{
		OFFSET 0.000000 10.000000 0.000000
		CHANNELS 3 Zrotation Xrotation Yrotation
		JOINT Head
		{
			OFFSET 0.000000 25.000000 0.000000
			CHANNELS 3 Zrotation Xrotation Yrotation
			End Site
			{
				OFFSET 0.000000 10.000000 0.000000
			}
		}
	}
	JOINT LeftUpLeg
	{
		OFFSET 9.000000 0.000000 0.000000
		CHANNELS 3 Zrotation Xrotation Yrotation
		JOINT LeftLeg
		{
			OFFSET 0.000000 -40.000000 0.000000
			CHANNELS 3 Zrotation Xrotation Yrotation
			End Site
			{
				OFFSET 0.000000 -40.000000 0.000000
			}
		}
	}
}
MOTION
BVH
    printf 'Frames: %s\nFrame Time: 0.0083333\n' "$_n" >> "$_f"
    awk -v n="$_n" -v noise="$_noise" 'BEGIN {
        srand(42);
        for (i = 0; i < n; i++) {
            t = i / 120.0; line = "";
            for (c = 0; c < 18; c++) {
                if (c < 3) v = (c == 1 ? 90 : 0) + 20 * sin(0.3 * t + c);
                else v = 40 * sin((0.7 + 0.13 * c) * t + c) + 5 * sin(3.1 * t * (c % 4 + 1));
                if (noise) v += (rand() - 0.5) * 2;
                line = line (c ? " " : "") sprintf("%.6f", v);
            }
            print line;
        }
    }' >> "$_f"
}

# motion_lines FILE: number of frame lines after "Frame Time:".
motion_lines() {
    awk 'seen && NF > 0 { n++ } /^[ \t]*Frame Time:/ { seen = 1 } END { print n + 0 }' "$1"
}
# frames_header FILE: the number after "Frames:".
frames_header() {
    awk '/^[ \t]*Frames:/ { print $2; exit }' "$1"
}

# flip_byte FILE OFFSET: invert the byte at OFFSET in place.
flip_byte() {
    _b=$(od -An -tu1 -j "$2" -N1 "$1" | tr -d ' ')
    _o=$(printf '%03o' $(( 255 - _b )))
    printf "\\$_o" | dd of="$1" bs=1 seek="$2" conv=notrunc 2>/dev/null
}

have() { command -v "$1" >/dev/null 2>&1; }

# Our binaries must exist, or every check would fail for the same reason.
if [ ! -x "$SISRZ" ] || [ ! -x "$UNSISRZ" ]; then
    echo "FAIL setup: SISRZ ($SISRZ) or UNSISRZ ($UNSISRZ) is not an executable"
    exit 1
fi
