#!/usr/bin/env bash
# demo.sh - round trip BVH clips through sisrz/unsisrz and print size and error (make demo).
#
# Usage: tools/demo.sh [FILE.bvh|DIR]...     (default: corpus/bvh/*.bvh)
# For each clip: sisrz -c FILE > x.sisr, unsisrz -c x.sisr > x.bvh, bvhcmp FILE x.bvh.
# Environment: SISRZ, UNSISRZ, BVHCMP (default ./sisrz ./unsisrz build/bvhcmp);
# DEMO_FLAGS extra sisrz options (e.g. DEMO_FLAGS=-9 or DEMO_FLAGS=--lossless).
# Sizes in bytes; ratio = original / compressed; xz = ratio of `xz -9` for comparison;
# errors are max and mean |original - decoded|, rotations in degrees, positions in file units.
set -u
top=$(cd "$(dirname "$0")/.." && pwd)
sisrz=${SISRZ:-$top/sisrz}
unsisrz=${UNSISRZ:-$top/unsisrz}
bvhcmp=${BVHCMP:-$top/build/bvhcmp}
for p in "$sisrz" "$unsisrz" "$bvhcmp"; do
    [ -x "$p" ] || { echo "demo.sh: $p not built (run make)" >&2; exit 2; }
done

files=()
[ $# -eq 0 ] && set -- "$top/corpus/bvh"
for a in "$@"; do
    if [ -d "$a" ]; then
        for f in "$a"/*.bvh; do [ -e "$f" ] && files+=("$f"); done
    elif [ -e "$a" ]; then
        files+=("$a")
    else
        echo "demo.sh: $a: no such file" >&2
        exit 2
    fi
done
[ ${#files[@]} -gt 0 ] || { echo "demo.sh: no .bvh files" >&2; exit 2; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/sisr-demo.XXXXXX") || exit 2
trap 'rm -rf "$tmp"' EXIT

# key=value field of a bvhcmp line
field() { sed -n "s/.*\\b$1=\\([^ ]*\\).*/\\1/p" <<<"$2"; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "-" }'; }

fmt='%-28s %7s %6s %10s %9s %7s %6s %9s %9s %9s %9s\n'
# shellcheck disable=SC2059 # the format is ours
printf "$fmt" file frames joints original sisr ratio xz-9 max_rot mean_rot max_pos mean_pos
status=0
tot_orig=0
tot_comp=0
for f in "${files[@]}"; do
    name=$(basename "$f")
    [ ${#name} -gt 28 ] && name="...${name: -25}"
    orig=$(wc -c <"$f" | tr -d ' ')
    joints=$(grep -c -i -E '^[[:space:]]*(ROOT|JOINT)([[:space:]]|$)' "$f")
    xzr=$(ratio "$orig" "$(xz -9 -c "$f" 2>/dev/null | wc -c | tr -d ' ')")
    # shellcheck disable=SC2086 # DEMO_FLAGS is a list of options
    if ! "$sisrz" ${DEMO_FLAGS:-} -c "$f" >"$tmp/x.sisr" 2>"$tmp/err"; then
        printf '%-28s sisrz failed: %s\n' "$name" "$(head -n 1 "$tmp/err")"
        status=1
        continue
    fi
    comp=$(wc -c <"$tmp/x.sisr" | tr -d ' ')
    if ! "$unsisrz" -c "$tmp/x.sisr" >"$tmp/x.bvh" 2>"$tmp/err"; then
        printf '%-28s unsisrz failed: %s\n' "$name" "$(head -n 1 "$tmp/err")"
        status=1
        continue
    fi
    line=$("$bvhcmp" "$f" "$tmp/x.bvh" 2>"$tmp/err")
    rc=$?
    if [ $rc -ne 0 ] || [ -z "$line" ]; then
        printf '%-28s bvhcmp failed (%d): %s\n' "$name" $rc "$(head -n 1 "$tmp/err")"
        status=1
        continue
    fi
    tot_orig=$((tot_orig + orig))
    tot_comp=$((tot_comp + comp))
    # shellcheck disable=SC2059
    printf "$fmt" "$name" "$(field frames "$line")" "$joints" "$orig" "$comp" \
        "$(ratio "$orig" "$comp")" "$xzr" "$(field max_rot "$line")" \
        "$(field mean_rot "$line")" "$(field max_pos "$line")" "$(field mean_pos "$line")"
done
if [ ${#files[@]} -gt 1 ] && [ "$tot_comp" -gt 0 ]; then
    # shellcheck disable=SC2059
    printf "$fmt" total "" "" "$tot_orig" "$tot_comp" "$(ratio "$tot_orig" "$tot_comp")" \
        "" "" "" "" ""
fi
exit $status
