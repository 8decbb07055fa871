#!/bin/sh
# bench/archive.sh - archives, threads and playback access (issue 6), on the 39 clips of
# ../shared/corpus.  Writes bench/archive-results.md.  About 4 minutes on 2 cores.
#   sizes     one archive (built-in dictionary, or --train on the archive's clips) against
#             one .sisr per clip, at -5 with the default method and with --method sisr
#             (where the dictionary is used), with tar | xz -9 for reference
#   threads   -T 2 against -T 1: the corpus archive made and restored, --train, and a 25-minute
#             single clip coded and decoded (its blocks in parallel); median of 3
#   playback  a one-hour archive (the corpus 12 times, under rep01..rep12): ns per pose through
#             the C API and random 100-frame ranges (latency, bytes read), default blocks and
#             256-frame blocks
# Usage: sh bench/archive.sh [CORPUS_DIR]
set -eu
cd "$(dirname "$0")/.."
corpus=${1:-../shared/corpus}
make -s libsisr.a sisrz
eval "$(make -s test-env)"
mkdir -p build
# shellcheck disable=SC2086
$SISR_CC $SISR_CFLAGS -o build/archive_bench bench/archive_bench.c $SISR_LDLIBS
top=$(pwd)
S=$top/sisrz
U=$top/unsisrz
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
mkdir "$tmp/corpus"
for a in "$corpus"/*.tar.xz; do tar -xJf "$a" -C "$tmp/corpus"; done
out=$tmp/report.md
cd "$tmp"
nclips=$(find corpus -name '*.bvh' | wc -l)
bvh_bytes=$(find corpus -name '*.bvh' -exec cat {} + | wc -c)

# median of 3 runs of a command, in seconds
med3() {
    for _i in 1 2 3; do
        _s=$(date +%s.%N)
        "$@" > /dev/null 2>&1
        _e=$(date +%s.%N)
        echo "$_e - $_s" | bc
    done | sort -n | sed -n 2p
}
ratio() { echo "scale=3; $1 / $2" | bc; }

{
echo "# Archives, threads and playback access"
echo
echo "\`sh bench/archive.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')),"
echo "the $nclips clips of ../shared/corpus ($bvh_bytes bytes of BVH)."
echo
echo "## Archive size"
echo
echo "| method | one .sisr per clip (sum) | archive, built-in dictionary | archive, --train on its clips | per clip / archive (built-in) | tar \\| xz -9 |"
echo "|---|---|---|---|---|---|"
} > "$out"
xz_bytes=$(tar -cf - corpus | xz -9 | wc -c)
for m in auto sisr; do
    per=0
    for f in $(find corpus -name '*.bvh' | LC_ALL=C sort); do
        b=$("$S" -q --method $m -c "$f" | wc -c)
        per=$((per + b))
    done
    "$S" -q --method $m -r corpus -o "b_$m.sisr"
    "$S" -q --method $m --train -r corpus -o "t_$m.sisr"
    bb=$(wc -c < "b_$m.sisr")
    tb=$(wc -c < "t_$m.sisr")
    echo "| $m | $per | $bb | $tb | $(ratio "$per" "$bb") | $xz_bytes |" >> "$out"
done
{
echo
echo "Ratios to the BVH: auto archive $(ratio "$bvh_bytes" "$(wc -c < b_auto.sisr)"):1, xz -9 $(ratio "$bvh_bytes" "$xz_bytes"):1."
echo
echo "## Threads: -T 2 against -T 1 (median of 3, seconds)"
echo
echo "| job | -T 1 | -T 2 | speed-up | same bytes |"
echo "|---|---|---|---|---|"
} >> "$out"
row() { # label, t1, t2, same
    echo "| $1 | $2 | $3 | $(ratio "$2" "$3") | $4 |" >> "$out"
}
t1=$(med3 "$S" -q -f -T 1 -r corpus -o a1.sisr)
t2=$(med3 "$S" -q -f -T 2 -r corpus -o a2.sisr)
row "make the corpus archive ($nclips clips, a clip per thread)" "$t1" "$t2" "$(cmp -s a1.sisr a2.sisr && echo yes || echo NO)"
t1=$(med3 sh -c "rm -rf x1 && $U -q -T 1 -C x1 a1.sisr")
t2=$(med3 sh -c "rm -rf x2 && $U -q -T 2 -C x2 a1.sisr")
row "restore it" "$t1" "$t2" "$(diff -r x1 x2 > /dev/null && echo yes || echo NO)"
t1=$(med3 "$S" -q -f -T 1 --train -r corpus -o tr1.sisr)
t2=$(med3 "$S" -q -f -T 2 --train -r corpus -o tr2.sisr)
row "--train on the archive's clips, then code them" "$t1" "$t2" "$(cmp -s tr1.sisr tr2.sisr && echo yes || echo NO)"
# a 25-minute clip: the longest CMU clip's motion repeated
f=$(ls -S corpus/cmu_daz/*.bvh | head -n 1)
n=$(grep -n '^Frame Time' "$f" | cut -d: -f1)
head -n $((n - 2)) "$f" > long.bvh
tail -n +$((n + 1)) "$f" > motion.txt
fr=$(wc -l < motion.txt)
reps=$((180000 / fr + 1))
echo "Frames: $((fr * reps))" >> long.bvh
sed -n "${n}p" "$f" >> long.bvh
i=0; while [ $i -lt $reps ]; do cat motion.txt; i=$((i + 1)); done >> long.bvh
long_s=$(echo "$fr * $reps / 120 / 60" | bc)
t1=$(med3 sh -c "$S -q -T 1 -c long.bvh > l1.sisr")
t2=$(med3 sh -c "$S -q -T 2 -c long.bvh > l2.sisr")
row "code one ${long_s}-minute clip ($(wc -c < long.bvh) bytes, its blocks in parallel)" "$t1" "$t2" "$(cmp -s l1.sisr l2.sisr && echo yes || echo NO)"
t1=$(med3 sh -c "$U -q -T 1 -c l1.sisr > d1.bvh")
t2=$(med3 sh -c "$U -q -T 2 -c l1.sisr > d2.bvh")
row "decode it" "$t1" "$t2" "$(cmp -s d1.bvh d2.bvh && echo yes || echo NO)"

# one hour: the corpus 12 times
mkdir hour
i=1; while [ $i -le 12 ]; do cp -r corpus "hour/rep$(printf %02d $i)"; i=$((i + 1)); done
"$S" -q -T 2 -r hour -o hour.sisr
"$S" -q -T 2 --block-frames 256 -r hour -o hour256.sisr
dur=$("$S" -l hour.sisr | tail -n 1 | awk '{print $2}')
{
echo
echo "## Playback access through the C API"
echo
echo "A one-hour archive: the corpus 12 times ($(find hour -name '*.bvh' | wc -l) clips, $dur s of motion)."
echo "One thread; ns per pose = time / frames for every clip decoded whole (median of 3)."
echo "ACL's figure for a full 43-joint CMU pose is about 370 ns (../shared/BASELINES.md)."
echo
echo "| blocks | archive bytes | measure | scope | time | | |"
echo "|---|---|---|---|---|---|---|"
} >> "$out"
for v in hour.sisr:4096 hour256.sisr:256; do
    file=${v%%:*} bf=${v##*:}
    "$top/build/archive_bench" "$file" 200 100 | sed "s/^|/| $bf | $(wc -c < "$file") |/" >> "$out"
done
cd "$top"
cp "$out" bench/archive-results.md
echo "bench/archive-results.md written" >&2
