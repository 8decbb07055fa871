#!/usr/bin/env bash
# tests/clients/addon.sh - the Blender add-on (blender/sisr_io) headless: import of .sisr clips
# (a one-clip file, a frame range, a clip of an archive by its path and from the Clip menu)
# against Blender's BVH import of unsisrz's output, and export at a bound and lossless
# (tests/clients/blender_addon.py).  Run by `make test-clients`
# after tests/clients/run.sh; needs Debian's blender (run.sh installs it as root) and the
# add-on's zip (`make blender-addon`).  Prints PASS/FAIL/SKIP lines; exits 1 on a failure.
set -u
REPO=$(cd "$(dirname "$0")/../.." && pwd)
cd "$REPO" || exit 1
BUILD=${SISR_BUILD:-build}
SISRZ=${SISRZ:-$REPO/sisrz}
ZIP=$REPO/$BUILD/sisr_io.zip
if ! command -v blender > /dev/null 2>&1; then echo "SKIP addon: blender not installed"; exit 0; fi
[ -f "$ZIP" ] || { echo "FAIL addon: $ZIP not built (make blender-addon)"; exit 1; }
TMP=$(mktemp -d "${TMPDIR:-/tmp}/sisr-addon.XXXXXX") || exit 1
trap 'rm -rf "$TMP"' EXIT
B=$REPO/corpus/bvh
"$SISRZ" -q -c "$B/walk.bvh" > "$TMP/walk.sisr" &&
"$SISRZ" -q -d -c "$TMP/walk.sisr" > "$TMP/walk.bvh" &&
"$SISRZ" -q --max-fk-error 1cm -c "$B/run.bvh" > "$TMP/run.sisr" &&
"$SISRZ" -q -d -c --frames 100:160 "$TMP/run.sisr" > "$TMP/run-100.bvh" &&
(cd "$B" && "$SISRZ" -q -o "$TMP/clips.sisr" walk.bvh jump.bvh run.bvh) &&
"$SISRZ" -q -d -c --clip jump.bvh "$TMP/clips.sisr" > "$TMP/jump.bvh" &&
"$SISRZ" -q -d -c --clip run.bvh "$TMP/clips.sisr" > "$TMP/run-a.bvh" || { echo "FAIL addon: sisrz"; exit 1; }
mkdir -p "$TMP/scripts"
BLENDER_USER_SCRIPTS=$TMP/scripts timeout 600 blender -b --factory-startup --python-exit-code 2 \
    --python tests/clients/blender_addon.py -- "$ZIP" "$TMP" \
    "one-clip:$TMP/walk.sisr::0:0:$TMP/walk.bvh" \
    "range:$TMP/run.sisr::100:60:$TMP/run-100.bvh" \
    "archive-clip:$TMP/clips.sisr:jump.bvh:0:0:$TMP/jump.bvh" \
    "archive-menu:$TMP/clips.sisr:#2:0:0:$TMP/run-a.bvh" > "$TMP/log" 2>&1
rc=$?
sed -n 's/^ADDON \([^ ]*\) status=\([A-Z]*\) \(.*\)/\2 addon \1: \3/p' "$TMP/log"
if [ "$rc" != 0 ] && ! grep -q '^ADDON .* status=FAIL' "$TMP/log"; then
    echo "FAIL addon: blender exit $rc"; tail -n 20 "$TMP/log"
fi
[ "$rc" = 0 ]
