#!/usr/bin/env bash
# bench/foundation.sh - the README's results table: per dataset of ../shared/corpus, the
# lossless ratio of sisr next to xz -9 and zstd -19, the lossy ratio at max errors 0.1, 0.5
# and 2 deg (vs float32 and vs the BVH text), and compress/decompress speed.
#   usage: bash bench/foundation.sh [CORPUS_DIR]     (default: ../shared/corpus)
# Every ratio is total bytes over total bytes of the dataset; every .sisr byte counts
# (header, skeleton, index).  Times are wall-clock seconds summed over the files, best of 3.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
src=${1:-$top/../shared/corpus}
SISRZ=$top/sisrz
UNSISRZ=$top/unsisrz
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for a in "$src"/*.tar.xz; do tar -xJf "$a" -C "$tmp"; done

now() { date +%s.%N; }
best3() { # best3 CMD... : best wall time of 3 runs, output discarded
    local best=999999 t0 t1 d
    for _ in 1 2 3; do
        t0=$(now); "$@" > /dev/null; t1=$(now)
        d=$(echo "$t1 - $t0" | bc -l); if (( $(echo "$d < $best" | bc -l) )); then best=$d; fi
    done
    echo "$best"
}
f32_of() { # raw float32 bytes of the motion: 4 x frames x channels (frames = data lines)
    awk 'BEGIN{c=0} /CHANNELS/{for(i=1;i<=NF;i++) if($i=="CHANNELS") c+=$(i+1)}
         m && NF {f++} /^[ \t]*Frame Time/{m=1} END{print 4*c*f}' "$1"
}

printf '| dataset | clips | BVH bytes | xz -9 | zstd -19 | sisr lossless | lossless / xz | e=0.1 vs f32 | vs BVH | e=0.5 vs f32 | vs BVH | e=2 vs f32 | vs BVH |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
speed_rows=()
for d in "$tmp"/*/; do
    name=$(basename "$d")
    files=("$d"*.bvh)
    bvh=0; f32=0; xzb=0; zsb=0; ll=0; declare -A lossy=([0.1]=0 [0.5]=0 [2]=0)
    txz=0; tzs=0; tll_c=0; tll_d=0; tl_c=0; tl_d=0; txz_d=0; tzs_d=0
    for f in "${files[@]}"; do
        bvh=$((bvh + $(stat -c %s "$f"))); f32=$((f32 + $(f32_of "$f")))
        xz -9 -c "$f" > "$tmp/x.xz"; xzb=$((xzb + $(stat -c %s "$tmp/x.xz")))
        zstd -19 -q -c "$f" > "$tmp/x.zst"; zsb=$((zsb + $(stat -c %s "$tmp/x.zst")))
        "$SISRZ" --lossless -c "$f" > "$tmp/l.sisr"; ll=$((ll + $(stat -c %s "$tmp/l.sisr")))
        "$UNSISRZ" -c "$tmp/l.sisr" | cmp -s - "$f" || { echo "lossless mismatch: $f" >&2; exit 1; }
        for e in 0.1 0.5 2; do
            "$SISRZ" --max-error "$e" -c "$f" > "$tmp/y.sisr"
            lossy[$e]=$((lossy[$e] + $(stat -c %s "$tmp/y.sisr")))
        done
        "$SISRZ" -c "$f" > "$tmp/d.sisr"
        txz=$(echo "$txz + $(best3 xz -9 -c "$f")" | bc -l)
        txz_d=$(echo "$txz_d + $(best3 xz -dc "$tmp/x.xz")" | bc -l)
        tzs=$(echo "$tzs + $(best3 zstd -19 -q -c "$f")" | bc -l)
        tzs_d=$(echo "$tzs_d + $(best3 zstd -dcq "$tmp/x.zst")" | bc -l)
        tll_c=$(echo "$tll_c + $(best3 "$SISRZ" --lossless -c "$f")" | bc -l)
        tll_d=$(echo "$tll_d + $(best3 "$UNSISRZ" -c "$tmp/l.sisr")" | bc -l)
        tl_c=$(echo "$tl_c + $(best3 "$SISRZ" -c "$f")" | bc -l)
        tl_d=$(echo "$tl_d + $(best3 "$UNSISRZ" -c "$tmp/d.sisr")" | bc -l)
    done
    r() { echo "scale=2; $1 / $2" | bc -l; }
    printf '| %s | %d | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$name" "${#files[@]}" "$bvh" \
        "$(r $bvh $xzb)" "$(r $bvh $zsb)" "$(r $bvh $ll)" "$(r $xzb $ll)" \
        "$(r $f32 ${lossy[0.1]})" "$(r $bvh ${lossy[0.1]})" "$(r $f32 ${lossy[0.5]})" "$(r $bvh ${lossy[0.5]})" \
        "$(r $f32 ${lossy[2]})" "$(r $bvh ${lossy[2]})"
    mb=$(echo "$bvh / 1000000" | bc -l)
    speed_rows+=("$(printf '| %s | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f |' "$name" \
        "$(echo "$mb / $txz" | bc -l)" "$(echo "$mb / $txz_d" | bc -l)" "$(echo "$mb / $tzs" | bc -l)" "$(echo "$mb / $tzs_d" | bc -l)" \
        "$(echo "$mb / $tll_c" | bc -l)" "$(echo "$mb / $tll_d" | bc -l)" "$(echo "$mb / $tl_c" | bc -l)" "$(echo "$mb / $tl_d" | bc -l)")")
    unset lossy
done
printf '\nSpeed, MB of BVH text per second (compress / decompress), including process start:\n\n'
printf '| dataset | xz -9 | zstd -19 | sisr lossless | sisr default (0.1 deg) |\n|---|---|---|---|---|\n'
printf '%s\n' "${speed_rows[@]}"
