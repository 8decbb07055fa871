#!/usr/bin/env bash
# bench/resample/run.sh - the resample-then-predict baseline of ../shared/BASELINES.md against
# sisr, at matched mean and max rotation error (the README's "Where sisr loses" figures).
#   bash bench/resample/run.sh        (about 20 minutes on 2 cores; results in $RSB_WORK)
# The baseline: unwrap, resample each channel to 10..60 fps (Catmull-Rom or natural cubic),
# order-2 prediction from decoded values with step 2e, zigzag varints, zstd -19, resample back.
# Provisional: the benchmark harness of the baselines issue replaces it.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
export RSB_WORK=${RSB_WORK:-/tmp/sisr-resample}
mkdir -p "$RSB_WORK/corpus" "$RSB_WORK/tmp"
for a in "$here"/../../../shared/corpus/*.tar.xz; do tar -xJf "$a" -C "$RSB_WORK/corpus"; done
cc -O2 -Wall -o "$RSB_WORK/rsb" "$here/resample_order2.c" -lm
cd "$RSB_WORK"
python3 "$here/sweep.py" base
python3 "$here/sweep.py" sisr
python3 "$here/analyze.py" > "$RSB_WORK/report.md"
echo "report: $RSB_WORK/report.md"
