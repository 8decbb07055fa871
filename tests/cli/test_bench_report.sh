#!/bin/sh
# test_bench_report.sh - sisr-bench's report.md as a user reads it: a reference row (gauss-rd,
# programs/bench/codec_gauss_rd.c) appears in the mean-error columns only, in parentheses,
# never in bold (it is not a codec), and not in the speed table; a real codec's row beside it
# keeps the bold best.
. "$(dirname "$0")/lib/common.sh"

fresh bench
run "$TOP/sisr-bench" --codecs wavelet,gauss-rd --points 3 --out out "$TOP/corpus/bvh/walk.bvh"
check "bench report: sisr-bench with the reference row runs" rc_is 0
grep '^| gauss-rd |' out/report.md > row.txt
grep '^| wavelet |' out/report.md | head -n 1 > wavelet.txt
na_count() { [ "$(grep -o 'n/a' row.txt | wc -l)" -eq 5 ]; }
check "bench report: one gauss-rd row (none in the speed table)" [ "$(wc -l < row.txt)" -eq 1 ]
check "bench report: its max and FK columns are n/a (5 of them)" na_count
check "bench report: its mean columns are in parentheses" grep -q '^| gauss-rd | (' row.txt
check "bench report: never in bold" sh -c '! grep -q "[*][*]" row.txt'
check "bench report: the best of each column is still a codec's (bold wavelet)" grep -q '[*][*]' wavelet.txt
check "bench report: results.csv has its rows" grep -q ',gauss-rd,' out/results.csv
finish
