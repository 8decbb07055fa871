#!/bin/sh
# pin_bytes.sh - the sha256 of what sisrz writes for each clip of a folder at each setting
# the pins cover (tests/pinned.sha256 holds them for corpus/bvh; tests/cli/test_pinned.sh
# checks them).  A change of these bytes is a format or encoder change: deliberate, with its
# reason in the commit, and the pins remade with
#     sh tools/pin_bytes.sh ./sisrz corpus/bvh > tests/pinned.sha256
# Usage: pin_bytes.sh SISRZ DIR   (every DIR/*.bvh, sorted; output "SHA256  CLIP  OPTIONS")
set -eu
sisrz=$(cd "$(dirname "$1")" && pwd)/$(basename "$1") dir=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/sisr-pin.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
for f in $(ls "$dir"/*.bvh | LC_ALL=C sort); do
    base=$(basename "$f")
    cp "$f" "$tmp/$base" # the CLIP stores the input's base name, not its folder
    for opts in -1 -2 -3 -4 -5 -6 -7 -8 -9 --lossless "--lossless --block-frames 16" \
                "--method sisr" "--method predictive" "--block-frames 16" "--max-fk-error 1cm" \
                "--max-fk-error 0.5 --block-frames 16" "--mean-error 0.25" \
                "--mean-error 0.1 --max-error 0.2 --block-frames 16"; do
        # shellcheck disable=SC2086
        "$sisrz" -q -f $opts "$tmp/$base" -o "$tmp/out.sisr" 2> /dev/null || [ $? = 2 ]
        printf '%s  %s  %s\n' "$(sha256sum < "$tmp/out.sisr" | cut -d' ' -f1)" "$base" "$opts"
    done
done
# archives of all of them: plain, and with a dictionary learned from them embedded
(cd "$tmp" && "$sisrz" -q -f -o all.sisr ./*.bvh && "$sisrz" -q -f --train -o train.sisr ./*.bvh)
printf '%s  %s  %s\n' "$(sha256sum < "$tmp/all.sisr" | cut -d' ' -f1)" "(all)" "-o archive"
printf '%s  %s  %s\n' "$(sha256sum < "$tmp/train.sisr" | cut -d' ' -f1)" "(all)" "--train -o archive"
