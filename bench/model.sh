#!/bin/sh
# bench/model.sh - the sparse model against the predictive coder, lever by lever (issue 3),
# on 6 CMU and 4 Bandai-Namco clips of ../shared/corpus at -3, -6 and -9.  Writes
# bench/model-levers.md (the summary) and bench/model-levers.csv (every run).
# About 5 minutes on 2 cores.  Usage: sh bench/model.sh [CORPUS_DIR]
set -eu
cd "$(dirname "$0")/.."
corpus=${1:-../shared/corpus}
make -s libsisr.a sisrz
eval "$(make -s test-env)"
mkdir -p build
# shellcheck disable=SC2086
$SISR_CC $SISR_CFLAGS -o build/model_levers bench/model_levers.c $SISR_LDLIBS
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
for a in "$corpus"/*.tar.xz; do tar -xJf "$a" -C "$tmp"; done
clips="cmu_daz/02_01 cmu_daz/02_03 cmu_daz/05_02 cmu_daz/07_12 cmu_daz/13_18 cmu_daz/13_30
bandai1/dataset-1_walk_normal_001 bandai1/dataset-1_run_happy_001
bandai1/dataset-1_dance-short_normal_001 bandai1/dataset-1_kick_normal_001"
files=
for c in $clips; do files="$files $tmp/$c.bvh"; done
start=$(date +%s)
# shellcheck disable=SC2086
build/model_levers -m -l 369 $files > "$tmp/out"
# A dictionary of the dataset's own: trained on the 14 other Bandai-Namco clips
others=$(find "$tmp/bandai1" -name '*.bvh' | LC_ALL=C sort | grep -v -e walk_normal_001 -e run_happy_001 -e dance-short_normal_001 -e kick_normal_001)
# shellcheck disable=SC2086
./sisrz -q --train $others -o "$tmp/bandai.sisd"
# shellcheck disable=SC2086
build/model_levers -m -b -l 369 -D "$tmp/bandai.sisd" $(echo "$files" | tr ' ' '\n' | grep bandai1) > "$tmp/own"
end=$(date +%s)
{
    echo "# The sparse model's levers (bench/model.sh)"
    echo
    echo "Measured $(date -u +%Y-%m-%d) with \`sh bench/model.sh\` in $((end - start)) s, built-in dictionary."
    echo "Clips: $(echo $clips | tr '\n' ' ')."
    echo
    echo "Each cell is the median over the clips of a dataset of the size against"
    echo "\`--method predictive\` at the same level (above 1: larger).  *sisr*: the model on every"
    echo "rotation channel (\`--method sisr\`); *residual only*: the same file without its"
    echo "activation bytes, i.e. what the model would cost if its activations were free;"
    echo "*auto*: the largest \`--method auto\` / predictive over the clips, with \"(model used)\" when"
    echo "auto kept the model in some block.  Every setting changes one thing from *base*"
    echo "(K 1, rho 0.5, 32 samples per instance, one rate per block, smoother 2, weight step"
    echo "1/4, target 0.05 deg, free or Eq. 1 form chosen per channel, atoms chosen by rate),"
    echo "except the rows that name several settings."
    sed -n '/^| dataset/,$p' "$tmp/out"
    echo
    echo "The base setting on the Bandai-Namco clips with a dictionary learned on the 14 other"
    echo "Bandai-Namco clips (\`sisrz --train\`, given with -D) instead of the built-in CMU one:"
    echo
    sed -n '/^| dataset/,$p' "$tmp/own" | grep -v '^| cmu'
} > bench/model-levers.md
grep -v '^|' "$tmp/out" | grep -v '^$' | sed "s|$tmp/||" > bench/model-levers.csv
echo "bench/model.sh: wrote bench/model-levers.md"
