#!/bin/sh
# bench/auto_vs_predictive.sh - --method auto against --method predictive on every clip of
# ../shared/corpus at every preset: total bytes per dataset and level, their ratio, the
# largest per-clip ratio, and how many blocks auto coded with the sparse model.  Writes
# bench/auto-vs-predictive.md.  About 3 minutes on 2 cores.
set -eu
cd "$(dirname "$0")/.."
corpus=${1:-../shared/corpus}
make -s sisrz
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
for a in "$corpus"/*.tar.xz; do tar -xJf "$a" -C "$tmp"; done
out=$tmp/rows
: > "$out"
find "$tmp" -name '*.bvh' | LC_ALL=C sort > "$tmp/list"
while read -r f; do
    ds=$(basename "$(dirname "$f")")
    for l in 1 2 3 4 5 6 7 8 9; do
        ./sisrz -q -$l --method predictive -c "$f" > "$tmp/p.sisr"
        ./sisrz -q -$l --method auto -c "$f" > "$tmp/a.sisr"
        mb=$(./sisrz -lv "$tmp/a.sisr" | sed -n 's/.*(\([0-9]*\) with the sparse model).*/\1/p')
        echo "$ds $l $(wc -c < "$tmp/p.sisr") $(wc -c < "$tmp/a.sisr") $mb" >> "$out"
    done
done < "$tmp/list"
{
    echo "# --method auto against --method predictive (bench/auto_vs_predictive.sh)"
    echo
    echo "Measured $(date -u +%Y-%m-%d) on the $(wc -l < "$tmp/list" | tr -d ' ') clips of ../shared/corpus, built-in dictionary."
    echo "predictive / auto: total bytes of the dataset (above 1: auto smaller); worst: the largest"
    echo "auto / predictive of a single clip; model blocks: blocks auto coded with the sparse model."
    echo
    echo "| dataset | preset | predictive bytes | auto bytes | predictive / auto | worst clip auto / predictive | model blocks |"
    echo "|---|---|---|---|---|---|---|"
    awk '{ k = $1 " " $2; p[k] += $3; a[k] += $4; m[k] += $5; r = $4 / $3; if (r > w[k]) w[k] = r; if (!(k in seen)) { seen[k] = 1; order[n++] = k } }
         END { for (i = 0; i < n; i++) { k = order[i]; split(k, f, " ");
               printf "| %s | -%s | %d | %d | %.4f | %.4f | %d |\n", f[1], f[2], p[k], a[k], p[k] / a[k], w[k], m[k] } }' "$out"
} > bench/auto-vs-predictive.md
echo "bench/auto_vs_predictive.sh: wrote bench/auto-vs-predictive.md"
