#!/usr/bin/env bash
# tests/clients/run.sh - do real BVH readers accept unsisrz's output, and do they compute the
# same motion from it as from the original?  (`make test-clients`; not part of `make test`.)
#
# For each clip: sisrz (default bound, --max-error 0.5, --max-fk-error 1cm, --lossless), unsisrz -c, then
#   blender  Blender's io_anim_bvh importer loads the decoded file (exit status via
#            --python-exit-code 2) and its world positions of every joint and End Site match
#            Blender's own positions for the original within the bound (tests/clients/blender_fk.py)
#   three    three.js's BVHLoader.parse() makes no console.error/warn call on the decoded file and
#            its world positions match three.js's own for the original (tests/clients/three_fk.mjs)
#   cmp      --lossless output is byte-identical to the original
# The tolerance per joint and frame is derived from the bounds `sisrz -lv` reports; see
# tests/clients/README.md.  Frames: all of them, or every k-th (and the last) for clips longer
# than SISR_CLIENTS_MAX_FRAMES (default 1000).
#
# Installs what is missing (as root): Debian's blender (apt-get), node/npm (apt-get), the npm
# package three (into $SISR_BUILD/clients/node_modules).  A reader that cannot be installed is
# SKIPped.  Prints PASS/FAIL/SKIP lines and "N passed, N failed"; exits 1 on any failure.
#
# Environment: SISR_BUILD (build), SISRZ (./sisrz), SISR_CORPUS_DIR (an unpacked
# ../shared/corpus; default: unpack /work/shared/corpus/*.tar.xz to a temp dir, or
# SISR_CORPUS_ARCHIVES), SISR_CLIENTS_CLIPS (space-separated clips, relative to the corpus or
# to the repository, e.g. "cmu_mb/01_01.bvh corpus/bvh/walk.bvh"), SISR_CLIENTS_MAX_FRAMES,
# SISR_CLIENTS_READERS ("blender three"), V=1 (show the readers' logs on failure in full).
set -u

REPO=$(cd "$(dirname "$0")/../.." && pwd)
cd "$REPO" || exit 1
BUILD=${SISR_BUILD:-build}
SISRZ=${SISRZ:-$REPO/sisrz}
CACHE=$REPO/$BUILD/clients
MAX_FRAMES=${SISR_CLIENTS_MAX_FRAMES:-1000}
READERS=${SISR_CLIENTS_READERS:-blender three}
if [ -z "${SISR_CORPUS_ARCHIVES:-}" ]; then
    for d in "$REPO/../shared/corpus" /work/shared/corpus; do
        ls "$d"/*.tar.xz > /dev/null 2>&1 && { SISR_CORPUS_ARCHIVES=$(ls "$d"/*.tar.xz); break; }
    done
fi
ARCHIVES=${SISR_CORPUS_ARCHIVES:-}
DEFAULT_CLIPS="cmu_daz/02_04.bvh cmu_mb/01_01.bvh cmu_mb_crlf/05_06.bvh cmu_iclone/007_01.bvh
  bandai1/dataset-1_dash_normal_001.bvh bandai1/dataset-1_dance-short_normal_001.bvh
  $(cd "$REPO" && ls corpus/bvh/*.bvh 2>/dev/null)"
CLIPS=${SISR_CLIENTS_CLIPS:-$DEFAULT_CLIPS}

mkdir -p "$CACHE/logs" || exit 1
TMP=$(mktemp -d "${TMPDIR:-/tmp}/sisr-clients.XXXXXX") || exit 1
trap 'rm -rf "$TMP"' EXIT
RESULTS=$CACHE/results.tsv
printf 'clip\tmode\treader\tstatus\tmax_ratio\tworst\tdev_worst\ttol_worst\tmax_dev\ttol_min\ttol_max\tframes\tchecked\tseconds\tnotes\n' > "$RESULTS"

npass=0 nfail=0 nskip=0
pass() { npass=$((npass + 1)); echo "PASS $*"; }
fail() { nfail=$((nfail + 1)); echo "FAIL $*"; }
skip() { nskip=$((nskip + 1)); echo "SKIP $*"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
is_root() { [ "$(id -u)" = 0 ]; }

# ---------------------------------------------------------------- installing the readers

apt_install() {   # apt_install PKG... (root only; apt-get update first if a package is unknown)
    local p
    for p in "$@"; do
        if ! apt-cache policy "$p" 2>/dev/null | grep -q 'Candidate: [0-9]'; then
            echo "clients: apt-get update"
            apt-get update >> "$CACHE/logs/apt.log" 2>&1 || return 1
            break
        fi
    done
    echo "clients: apt-get install -y --no-install-recommends $* (log: $BUILD/clients/logs/apt.log)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "$@" \
        >> "$CACHE/logs/apt.log" 2>&1
}

HAVE_BLENDER=0 HAVE_THREE=0 WHY_BLENDER= WHY_THREE=
case " $READERS " in *" blender "*)
    t0=$(now)
    if ! command -v blender > /dev/null 2>&1; then
        if is_root; then apt_install blender || WHY_BLENDER="apt-get install blender failed"
        else WHY_BLENDER="blender not installed (run as root to install it)"; fi
    fi
    if command -v blender > /dev/null 2>&1; then
        HAVE_BLENDER=1
        echo "clients: $(blender --version 2>/dev/null | head -1) ($(since "$t0") s to check/install)"
    fi ;;
*) WHY_BLENDER="not in SISR_CLIENTS_READERS" ;; esac

case " $READERS " in *" three "*)
    t0=$(now)
    if ! command -v node > /dev/null 2>&1 || ! command -v npm > /dev/null 2>&1; then
        if is_root; then apt_install nodejs npm || WHY_THREE="apt-get install nodejs npm failed"
        else WHY_THREE="node/npm not installed"; fi
    fi
    LOADER=$CACHE/node_modules/three/examples/jsm/loaders/BVHLoader.js
    if [ -z "$WHY_THREE" ] && [ ! -f "$LOADER" ]; then
        echo "clients: npm install --prefix $BUILD/clients three"
        npm install --prefix "$CACHE" --no-audit --no-fund three >> "$CACHE/logs/npm.log" 2>&1 \
            || WHY_THREE="npm install three failed (see $BUILD/clients/logs/npm.log)"
    fi
    if [ -z "$WHY_THREE" ] && [ -f "$LOADER" ]; then
        HAVE_THREE=1
        echo "clients: node $(node --version), three $(sed -n 's/^  "version": "\(.*\)",/\1/p' \
            "$CACHE/node_modules/three/package.json") ($(since "$t0") s to check/install)"
    fi ;;
*) WHY_THREE="not in SISR_CLIENTS_READERS" ;; esac
export SISR_THREE_MODULES=$CACHE/node_modules

# ---------------------------------------------------------------- the clips

if [ -n "${SISR_CORPUS_DIR:-}" ]; then
    CORPUS=$SISR_CORPUS_DIR
else
    CORPUS=$TMP/corpus
    mkdir -p "$CORPUS"
    for a in $ARCHIVES; do tar -xJf "$a" -C "$CORPUS" || echo "clients: cannot unpack $a"; done
fi

# Properties of a BVH file that the readers care about (reported with the results).
describe() {   # describe FILE -> "frames_header=N lines=N eol=LF|CRLF|mixed frame_time=TEXT"
    awk '{ if (sub(/\r$/, "")) cr++; else lf++ }
         m == 1 && /^Frames:/ { fr = $2 } m == 1 && /^Frame Time:/ { ft = $3; m = 2; next }
         /^MOTION/ { m = 1 } m == 2 && NF { n++ }
         END { printf "frames_header=%s lines=%d eol=%s frame_time=%s", fr, n,
               cr && lf ? "mixed" : cr ? "CRLF" : "LF", ft }' "$1"
}

field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<< "$2"; }

# report CLIP MODE READER RESULT_LINE SECONDS -> PASS/FAIL line + results.tsv row
report() {
    local clip=$1 mode=$2 reader=$3 r=$4 secs=$5 st
    st=$(field status "$r")
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$clip" "$mode" \
        "$reader" "$st" "$(field max_ratio "$r")" "$(field worst "$r")" "$(field dev_worst "$r")" \
        "$(field tol_worst "$r")" "$(field max_dev "$r")" "$(field tol_min "$r")" \
        "$(field tol_max "$r")" "$(field frames "$r")" "$(field checked "$r")" "$secs" \
        "$(field notes "$r")" >> "$RESULTS"
    local msg="$reader $mode $clip: $(field checked "$r")/$(field frames "$r") frames,\
 $(field points "$r") points"
    [ -n "$(field max_ratio "$r")" ] && msg="$msg, max dev/tol $(field max_ratio "$r") at\
 $(field worst "$r") (dev $(field dev_worst "$r"), tol $(field tol_worst "$r")),\
 max dev $(field max_dev "$r")"
    local notes; notes=$(field notes "$r")
    [ -n "$notes" ] && [ "$notes" != - ] && msg="$msg, notes: $notes"
    if [ "$st" = PASS ]; then pass "$msg (${secs} s)"; else fail "$msg (${secs} s)"; fi
}

# run_reader READER MODE CLIP LOG CMD... : one checker run (original + one decoded file)
run_reader() {
    local reader=$1 mode=$2 clip=$3 log=$4; shift 4
    local t0 rc line secs; t0=$(now)
    "$@" > "$log" 2>&1; rc=$?
    secs=$(since "$t0")
    line=$(grep "^FKRESULT label=$mode " "$log" | tail -1)
    if [ -n "$line" ]; then
        report "$clip" "$mode" "$reader" "$line" "$secs"
        [ "$rc" != 0 ] && [ "${V:-}" = 1 ] && sed 's/^/    | /' "$log"
        [ "$rc" != 0 ] && [ "$(field status "$line")" = PASS ] &&
            fail "$reader $mode $clip: checker exit $rc after PASS (see $log)"
        return 0
    fi
    # No result line: the reader (or the script) failed; say where and why.
    local stage where err
    stage=$(grep '^FKSTAGE' "$log" | tail -1 | cut -d' ' -f2-)
    where=$(grep -o 'File "[^"]*", line [0-9]*' "$log" | tail -1 | sed 's|File "[^"]*/||; s|", line |:|')
    err=$(grep -E '^[A-Za-z_.]*(Error|Exception): ' "$log" | grep -v -e '^Error: ' -e Traceback | tail -1)
    [ -z "$err" ] && err=$(grep -v '^FK' "$log" | grep -v '^ *$' | tail -1)
    fail "$reader $mode $clip: exit $rc during '${stage:-start}'${where:+ at $where}: ${err:-no output} (log: $log) (${secs} s)"
    printf '%s\t%s\t%s\tFAIL\t\t\t\t\t\t\t\t\t\t%s\texit %s at %s: %s\n' "$clip" "$mode" \
        "$reader" "$secs" "$rc" "${where:-?}" "$err" >> "$RESULTS"
    [ "${V:-}" = 1 ] && sed 's/^/    | /' "$log"
    return 0
}

MODES_LOSSY="default max0.5 fk1cm"
T_ALL=$(now)
for clip in $CLIPS; do
    if [ -f "$CORPUS/$clip" ]; then orig=$CORPUS/$clip
    elif [ -f "$REPO/$clip" ]; then orig=$REPO/$clip
    else skip "$clip: not found (corpus $CORPUS)"; continue; fi
    tag=$(echo "$clip" | tr '/' '_' | sed 's/\.bvh$//')
    dir=$TMP/$tag; mkdir -p "$dir"
    nfr=$(awk '/^Frames:/ { sub(/\r$/, ""); print $2 + 0; exit }' "$orig")
    step=$(( (nfr + MAX_FRAMES - 1) / MAX_FRAMES )); [ "$step" -lt 1 ] && step=1
    echo "== $clip ($nfr frames, every ${step}. frame checked; original: $(describe "$orig"))"

    SUBMITTED=
    for mode in $MODES_LOSSY lossless; do
        case $mode in
            default)  opts=() ;;
            max0.5)   opts=(--max-error 0.5) ;;
            fk1cm)    opts=(--max-fk-error 1cm) ;;
            lossless) opts=(--lossless) ;;
        esac
        t0=$(now)
        "$SISRZ" -c "${opts[@]}" "$orig" > "$dir/$mode.sisr" 2> "$dir/$mode.err"; rc=$?
        # Exit 2 is a warning (kept in the log line), 1 an error.
        if [ "$rc" != 0 ] && [ "$rc" != 2 ]; then
            fail "sisrz $mode $clip: exit $rc: $(head -c 300 "$dir/$mode.err")"; continue
        fi
        [ -s "$dir/$mode.err" ] && echo "   sisrz $mode (exit $rc): $(head -c 300 "$dir/$mode.err" | tr '\n' ' ')"
        "$SISRZ" -d -c "$dir/$mode.sisr" > "$dir/$mode.bvh" 2> "$dir/$mode.err"; rc=$?
        if [ "$rc" != 0 ] && [ "$rc" != 2 ]; then
            fail "unsisrz $mode $clip: exit $rc: $(head -c 300 "$dir/$mode.err")"; continue
        fi
        [ -s "$dir/$mode.err" ] && echo "   unsisrz $mode (exit $rc): $(head -c 300 "$dir/$mode.err" | tr '\n' ' ')"
        codec_s=$(since "$t0")
        size=$(wc -c < "$dir/$mode.sisr")
        if [ "$mode" = lossless ]; then
            if cmp -s "$orig" "$dir/$mode.bvh"; then
                pass "cmp lossless $clip: decoded file byte-identical ($size B .sisr, ${codec_s} s)"
                printf '%s\tlossless\tcmp\tPASS\t\t\t\t\t\t\t\t%s\t\t%s\t-\n' "$clip" "$nfr" "$codec_s" >> "$RESULTS"
            else
                fail "cmp lossless $clip: $(cmp "$orig" "$dir/$mode.bvh" 2>&1 | head -1)"
                printf '%s\tlossless\tcmp\tFAIL\t\t\t\t\t\t\t\t%s\t\t%s\tdiffers\n' "$clip" "$nfr" "$codec_s" >> "$RESULTS"
            fi
            continue
        fi
        if [ "$mode" = fk1cm ]; then   # the world-space bound, as the checkers' "fk" tolerance
            bounds=$("$SISRZ" -lv "$dir/$mode.sisr" 2>/dev/null |
                sed -n 's/.*world space: .* within \([^ ]*\) units.*/fk \1/p')
        else
            bounds=$("$SISRZ" -lv "$dir/$mode.sisr" 2>/dev/null |
                sed -n 's/.*bounds: *rotation \([^ ]*\) deg, position \([^ ]*\) units.*/\1 \2/p')
        fi
        read -r rot pos <<< "$bounds"
        if [ -z "${rot:-}" ] || [ -z "${pos:-}" ]; then
            fail "sisrz -lv $mode $clip: no 'bounds: rotation X deg, position Y units' line"; continue
        fi
        echo "   $mode: bound $rot deg, $pos units; $size B .sisr (${codec_s} s); decoded: $(describe "$dir/$mode.bvh")"
        echo "$rot $pos" > "$dir/$mode.bounds"
        SUBMITTED="$SUBMITTED $mode"
    done
    for mode in $SUBMITTED; do
        read -r rot pos < "$dir/$mode.bounds"
        if [ "$HAVE_BLENDER" = 1 ]; then
            run_reader blender "$mode" "$clip" "$CACHE/logs/blender_${tag}_$mode.log" \
                timeout 900 blender -b --factory-startup --python-exit-code 2 \
                --python "$REPO/tests/clients/blender_fk.py" -- "$orig" "$step" \
                "$mode" "$dir/$mode.bvh" "$rot" "$pos"
        else
            skip "blender $mode $clip: $WHY_BLENDER"
        fi
        if [ "$mode" = fk1cm ] && [ "$HAVE_THREE" = 1 ] &&
            awk '/CHANNELS/ && /position/ { n++ } END { exit !(n > 1) }' "$orig"; then
            skip "three $mode $clip: three.js adds position channels to OFFSET (BVH.md 1.3), the world-space bound is kept where they replace it (Blender, BVHView, SPEC.md 10.1)"
        elif [ "$HAVE_THREE" = 1 ]; then
            run_reader three "$mode" "$clip" "$CACHE/logs/three_${tag}_$mode.log" \
                timeout 900 node "$REPO/tests/clients/three_fk.mjs" "$orig" "$step" \
                "$mode" "$dir/$mode.bvh" "$rot" "$pos"
        else
            skip "three $mode $clip: $WHY_THREE"
        fi
    done
    # Keep the decoded files of a clip that failed somewhere, for a closer look.
    if awk -F'\t' -v c="$clip" '$1 == c && $4 == "FAIL" { f = 1 } END { exit !f }' "$RESULTS"; then
        mkdir -p "$CACHE/failed/$tag" && cp "$dir"/*.bvh "$CACHE/failed/$tag/" &&
            echo "   decoded files kept in $BUILD/clients/failed/$tag/"
    fi
    rm -rf "$dir"
done

echo "clients: results in $BUILD/clients/results.tsv, logs in $BUILD/clients/logs/ ($(since "$T_ALL") s)"
[ "$nskip" -gt 0 ] && echo "clients: $nskip skipped"
echo "$npass passed, $nfail failed"
[ "$nfail" -eq 0 ]
