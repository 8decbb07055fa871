#!/bin/sh
# tools/bench.sh CORPUS_DIR OUT_DIR POINTS [CODECS] - `make bench`: unpacks the shared corpus
# (its *.tar.xz) into a temporary folder, or falls back to the project's own corpus/bvh clips
# when it is absent, and runs sisr-bench on every clip with every codec (or only the
# comma-separated CODECS, e.g. sisr,wavelet,acl).  The datasets are the clips' folders
# (bandai1, cmu_daz, ...).
set -eu
corpus=$1 out=$2 points=$3 codecs=${4:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
if ls "$corpus"/*.tar.xz > /dev/null 2>&1; then
    for a in "$corpus"/*.tar.xz; do tar -xJf "$a" -C "$tmp"; done
    src=$tmp
else
    echo "bench: $corpus not found: using the project's corpus/bvh clips" >&2
    make -s corpus
    mkdir -p "$tmp/corpus"
    cp corpus/bvh/*.bvh "$tmp/corpus/"
    src=$tmp
fi
mkdir -p "$out"
./sisr-bench ${codecs:+--codecs "$codecs"} --points "$points" --out "$out" "$src"
# the report names the temporary folder in its command line: show the portable one
sed -i "s|$tmp|CORPUS|g" "$out/report.md" "$out/results.csv"
