#!/usr/bin/env bash
# bench/paper.sh - reproduce Table 1 (fitting error) and Table 2 (compression ratio) of the
# paper in ../shared/paper with the sparse model alone (tools/paper_repro.c), on the CMU
# clips of ../shared/corpus, and write bench/paper-results.md.
#   usage: bash bench/paper.sh [CORPUS_DIR]     (default: ../shared/corpus)
# Builds libsisr.a (make) and build/paper_repro with the project's flags (make test-env),
# unpacks cmu-dev.tar.xz into a temporary directory (removed at exit), then runs:
#   1. the split below (main results), seed of sparse_learn_defaults;
#   2. the same split with another seed (sensitivity of the random initialisation);
#   3. the dictionary learned on all 21 CMU clips of the corpus (training time only).
# About 1 minute on a 2-core machine.  Deterministic (fixed seeds).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
src=${1:-$top/../shared/corpus}
out=$top/bench/paper-results.md
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
tar -xJf "$src/cmu-dev.tar.xz" -C "$tmp"
c=$tmp/cmu_daz

# The split (labels from MANIFEST.tsv): the walking and running clips of cmu_daz.
#   training:      02_01 02_02 (subject 2), 05_01 (subject 5), 07_01 07_04 (subject 7): walks
#   novel walking: 10_04 (subject 10, not in the training set), 07_12 (brisk walk, subject 7)
#   novel running: 02_03 (run/jog, subject 2; the only pure run of cmu_daz)
train=("$c/02_01.bvh" "$c/02_02.bvh" "$c/05_01.bvh" "$c/07_01.bvh" "$c/07_04.bvh")
walk=("$c/10_04.bvh" "$c/07_12.bvh")
run=("$c/02_03.bvh")

cd "$top"
make -s libsisr.a
eval "$(make -s test-env)" # SISR_CC, SISR_CFLAGS (config.mk: warnings, -ffp-contract=off), SISR_LDLIBS
mkdir -p "$SISR_BUILD"
# shellcheck disable=SC2086 # the flag strings are word lists
$SISR_CC $SISR_CFLAGS -o "$SISR_BUILD/paper_repro" tools/paper_repro.c $SISR_LDLIBS
tool=$SISR_BUILD/paper_repro

t0=$(date +%s.%N)
"$tool" -t "${train[@]}" -w "${walk[@]}" -r "${run[@]}" > "$tmp/main.md" 2> "$tmp/main.log" ||
    { tail -20 "$tmp/main.log" >&2; exit 1; }
"$tool" --seed 12345 --sweep "" -t "${train[@]}" -w "${walk[@]}" -r "${run[@]}" \
    > "$tmp/seed.md" 2> "$tmp/seed.log" || { tail -20 "$tmp/seed.log" >&2; exit 1; }
mapfile -t all21 < <(cd "$tmp" && find cmu_daz cmu_mb cmu_mb_crlf cmu_iclone -name '*.bvh' | sort)
"$tool" --sweep "" -t "${all21[@]/#/$tmp/}" > "$tmp/all21.md" 2> "$tmp/all21.log" ||
    { tail -20 "$tmp/all21.log" >&2; exit 1; }
t1=$(date +%s.%N)

cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)
{
    echo "# The paper's Table 1 and Table 2 with the sparse model alone"
    echo
    echo "Measured by \`bash bench/paper.sh\` (tools/paper_repro.c) on $(date -u +%Y-%m-%d),"
    echo "$(nproc) cores ($cpu), OpenBLAS threads: ${OPENBLAS_NUM_THREADS:-default}."
    echo "Whole script: $(printf '%.0f' "$(echo "$t1 - $t0" | bc -l)") s for the three runs below."
    cat <<'EOF'

What is reproduced: the paper learns N = 15 bases of L = 100 samples on its own data, fits
novel walking and running clips of the Bonn (HDM05) database with them, and reports the mean
fitting error per joint and frame (Table 1: 2.36, 3.18, 3.56 deg) and the compression ratio
on CMU data (Table 2: 19:1 with float weights, 37:1 with quantised weights).  Here the
training and the novel clips all come from the CMU corpus of ../shared (cmu_daz, the cgspeed
"Daz-friendly" BVH, 120 fps), and the model is used alone: no residual is coded, the error is
what the model misses.

Choices (details in the header of tools/paper_repro.c):

- Split: training = the five walks 02_01, 02_02, 05_01, 07_01, 07_04 (subjects 2, 5, 7);
  novel walking = 10_04 (subject 10, who is not in the training set) and 07_12 (brisk walk of
  subject 7); novel running = 02_03 (the only pure run in cmu_daz; subject 2, whose walks are
  in the training set).  No running clip is in the training set, so "novel running" is also
  a novel action.  13_30 (jumping jacks, squats, jog) is not used: mostly not walking or
  running.  The other CMU folders (cmu_mb, cmu_mb_crlf, cmu_iclone) hold the same motions in
  other skeletons (e.g. cmu_mb_crlf/02_01 = cmu_daz/02_01), so they cannot serve as novel
  clips; they are only in the timing run.
- Pre-processing: first frame skipped (the cgspeed T-pose reference frame), every rotation
  channel unwrapped and its mean removed (the mean is stored, 4 bytes per channel, counted),
  speed normalisation by seg_analyze_bvh (factor = 100 / average instance length) and
  Catmull-Rom resampling to the model rate; position channels are not modelled and not
  counted.
- Stopping rule: a budget, the paper's sparsity: rho = 1 activation per L = 100 model
  samples per joint, i.e. one activation (up to K = 4 bases per channel) per action
  instance - "a joint movement that has 100 data samples can be described by only four
  coefficients" (paper 5.3).  max_atoms = ceil(rho * m / L) per joint, target_rms = 0, so no
  clip gets more than its share whatever its error; mu1 = 0.5 as in Eq. 4.  The same budget
  (per window of 400 samples) in the learning.  The sweep shows other budgets with the same
  dictionary.
- Error: the reconstruction is resampled back to the clip's frame count and compared with
  the original unwrapped channels at 120 fps.  Headline: mean absolute error per channel and
  frame over the 17 moving joints of the 43 (the other 26 - fingers, eyes, toes - never move
  in these files and are fitted exactly by their mean: counting them would divide the error
  by about 2.5).  The paper's "per joint" may also mean the error of the joint's rotation as
  a whole: the per-joint row gives the L2 norm of the joint's three channel errors.
- Sizes: (i) every coefficient as 16-bit time + 8-bit basis id + float32 weight (7 bytes);
  (ii) the same with an 8-bit weight (4 bytes), quantised uniformly per joint with step
  max weight / 255 (one float32 scale per joint), coefficients that round to zero dropped;
  both + 4 bytes per clip (model sample count) + per channel a float32 mean and a 16-bit
  coefficient count.  The dictionary (15 x 100 float32 = 6000 bytes) is counted once per
  column where shown.  Ratios are against frames x rotation channels x 4 bytes, for the 129
  rotation channels of the file and for the channels of the moving joints only.

## Main run (seed of sparse_learn_defaults)

EOF
    cat "$tmp/main.md"
    echo
    echo "## Same split, another dictionary seed (--seed 12345)"
    echo
    sed -n '/^### Table 1/,/^### Table 2/p' "$tmp/seed.md" | sed '$d'
    sed -n '/^| (i) float32 weights: 16-bit time + 8-bit id + f32 weight, all channels/p;/^| (ii) quantised: .*all channels/p;/^| (i) float32 weights, moving joints/p;/^| (ii) quantised, moving joints/p' "$tmp/seed.md" |
        { echo "| Table 2 (same columns as above) | paper | training | novel walking | novel running | all clips |"; echo "|---|---|---|---|---|---|"; cat; }
    echo
    echo "## Training time on all 21 CMU clips of the corpus"
    echo
    echo "The dictionary learned on every CMU clip (cmu_daz, cmu_mb, cmu_mb_crlf, cmu_iclone: three"
    echo "skeletons, 60 and 120 fps; the project's target is under 60 s on 2 cores), same parameters:"
    echo
    sed -n '/^### Training time/,$p' "$tmp/all21.md" | sed '1,2d'
    echo
    echo "Fit of all 21 clips with that dictionary (rho = 1, mean abs error per channel and frame):"
    echo
    sed -n '/^### Table 1/,/^### Table 2/p' "$tmp/all21.md" | sed '1,2d;$d' |
        awk -F'|' 'NR<=2 || /moving joints\*\*|per moving joint per frame|all rotation channels|activations per second per moving/ {print "|" $2 "|" $3 "|"}'
} > "$out"
echo "wrote $out"
