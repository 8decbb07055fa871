#!/bin/sh
# make_seeds.sh - remakes the structure-aware seeds of the fuzz targets that read .sisr and
# .sisd bytes (fuzz/seeds/{container,decode,archive,dict}/), one of each kind of file the
# encoder writes, from the project's own clips (corpus/bvh) cut to a few frames so that each
# seed stays a few KB (a big seed slows every execution).  Run from the top after `make`:
#     sh fuzz/make_seeds.sh
# The encoder is deterministic: the same tree gives the same bytes.
set -eu
Z=${SISRZ:-$(pwd)/sisrz}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

# cut IN N OUT: the clip's header and its first N frames, with Frames: saying N
cut() {
    awk -v n="$2" 'hdr && ++k > n { exit }
        !hdr && /^Frames:/ { print "Frames: " n; next }
        { print }
        /^Frame Time:/ { hdr = 1 }' "$1" > "$3"
}

B=corpus/bvh
mkdir -p "$T/a"
cut $B/walk.bvh 12 "$T/walk12.bvh"
cut $B/run.bvh 20 "$T/run20.bvh"
cut $B/walk.bvh 40 "$T/walk40.bvh"
cut $B/jump.bvh 48 "$T/jump48.bvh"
cut $B/walk30_allpos.bvh 4 "$T/allpos4.bvh"
sed 's/$/\r/' "$T/walk12.bvh" > "$T/crlf12.bvh"
for c in walk run jump; do cut $B/$c.bvh 8 "$T/a/$c.bvh"; done
for c in walk run; do cut $B/$c.bvh 24 "$T/$c.bvh"; done

S=$T/seeds
mkdir -p "$S"
$Z -q -c "$T/walk12.bvh" > "$S/lossy.sisr"
# the default is the playback coding (flags2 PLAYBACK, since sisr 0.7): the range coder too
$Z -q -c --no-playback "$T/walk12.bvh" > "$S/lossy-rc.sisr"
$Z -q -c --no-playback --block-frames 16 "$T/jump48.bvh" > "$S/blocks-b16-rc.sisr"
$Z -q -c --no-playback --max-fk-error 1 "$T/walk12.bvh" > "$S/fk-rc.sisr"
$Z -q -c -9 --block-frames 16 "$T/walk40.bvh" > "$S/playback-9-b16.sisr"
$Z -q -c --lossless --block-frames 16 "$T/run20.bvh" > "$S/lossless-b16.sisr"
$Z -q -c --method sisr "$T/walk40.bvh" > "$S/model.sisr"
$Z -q -c --block-frames 16 "$T/jump48.bvh" > "$S/blocks-b16.sisr"
$Z -q -c "$T/crlf12.bvh" > "$S/crlf.sisr"
$Z -q -c --lossless "$T/allpos4.bvh" > "$S/allpos-lossless.sisr"
# values padded past their decimals (CLIP flag ZEROS), an integer in the first frame
awk 'm { for (i = 1; i <= NF; i++) $i = (NR == f + 1 && i == 3) ? "17" : $i "00" } { print }
     /^Frame Time/ { m = 1; f = NR }' "$T/run20.bvh" > "$T/run20-padded.bvh"
$Z -q -c --lossless --block-frames 16 "$T/run20-padded.bvh" > "$S/lossless-zeros-b16.sisr"
# ... and as BVH for the round trip (mode byte 1: lossless), so that ZEROS is coded there
mkdir -p fuzz/seeds/roundtrip
{ printf '\001'; cat "$T/run20-padded.bvh"; } > fuzz/seeds/roundtrip/lossless-padded.bin
# the world-space bound (CLIP flag FK: its channel table, a step scale per block)
$Z -q -c --max-fk-error 1 "$T/walk12.bvh" > "$S/fk.sisr"
$Z -q -c --mean-error 0.2 --max-error 1 --block-frames 16 "$T/walk40.bvh" > "$S/transform-b16.sisr"
$Z -q -c --mean-error 0.1 "$T/walk40.bvh" > "$S/transform-mixed.sisr"
$Z -q -c --mean-error 0.2 --max-fk-error 1 --block-frames 16 "$T/walk40.bvh" > "$S/transform-fk-b16.sisr"
$Z -q -c --max-fk-error 2 --method sisr --block-frames 16 "$T/walk40.bvh" > "$S/fk-model-b16.sisr"
(cd "$T/a" && $Z -q -o ../seeds/archive3.sisr walk.bvh run.bvh jump.bvh)
# with the dictionary learnt from its clips embedded, and used by every block (relative
# paths: an absolute one is stored without its '/', with a warning)
(cd "$T" && $Z -q --method sisr --train walk.bvh run.bvh -o seeds/archive-dict.sisr)

for t in container decode archive; do
    mkdir -p fuzz/seeds/$t
    cp "$S"/*.sisr fuzz/seeds/$t/
done
mkdir -p fuzz/seeds/dict
$Z -q -f --train $B/*.bvh -o fuzz/seeds/dict/corpus.sisd
# the built-in image, from its generated source
printf '%b' "$(sed -n '/sisri_builtin_sisd\[\] = {/,/^};/p' lib/common/dict_builtin.c | tr -c '0-9\n' ' ' |
    awk '{ for (i = 1; i <= NF; i++) printf "\\0%03o", $i }')" > fuzz/seeds/dict/builtin.sisd
ls -l fuzz/seeds/container fuzz/seeds/dict
