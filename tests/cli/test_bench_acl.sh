#!/bin/sh
# test_bench_acl.sh - the ACL baseline of sisr-bench (programs/bench/codec_acl.cpp, issue 15),
# which is built only when ../shared/third_party holds ACL 2.1.0 and rtm (SKIP otherwise):
#   1. its object (make, only when stale: ACL's headers take a while) and
#      tests/programs/bench/acl_test.c linked with it and libstdc++: round trip, bytes,
#      damage, pose timer (that program's PASS/FAIL lines);
#   2. sisr-bench linked with it: `--codecs acl` on corpus/bvh/walk.bvh writes ACL's rows,
#      with a decode time per pose, into results.csv and report.md.
. "$(dirname "$0")/lib/common.sh"

shared=${SISR_SHARED:-$TOP/../shared}
if [ ! -f "$shared/third_party/acl-2.1.0/includes/acl/compression/compress.h" ] ||
   [ ! -f "$shared/third_party/rtm/includes/rtm/qvvf.h" ]; then
    skip "bench acl" "$shared/third_party (ACL 2.1.0 and rtm) not found"
    finish
fi
if [ -z "${SISR_CFLAGS:-}" ]; then
    eval "$(cd "$TOP" && make -s test-env)" || { fail "bench acl: make test-env" "failed"; finish; }
fi
target=${SISR_BUILD:-build}/programs/bench/codec_acl.o
case $target in /*) obj=$target ;; *) obj=$TOP/$target ;; esac

fresh acl
if (cd "$TOP" && make -s BUILD="${SISR_BUILD:-build}" SHARED="$shared" "$target") > make.log 2>&1; then
    pass "bench acl: codec_acl.o builds against $shared/third_party"
else
    fail "bench acl: codec_acl.o builds" "$(tail -n 5 make.log | tr '\n' '|' | cut -c1-300)"
    finish
fi

: "${SISR_CC:=cc}"
# shellcheck disable=SC2086 # the flag strings are meant to be split
if (cd "$TOP" && $SISR_CC $SISR_CFLAGS -Itests -o "$T/acl/acl_test" tests/programs/bench/acl_test.c \
        "$obj" $SISR_LDLIBS -lstdc++) > cc.log 2>&1; then
    pass "bench acl: acl_test builds"
    SISR_TOP=$TOP ./acl_test > unit.log 2>&1
    rc=$?
    cat unit.log
    if [ $rc -ne 0 ] && ! grep -q '^FAIL ' unit.log; then
        fail "bench acl: acl_test" "exit status $rc: $(tail -n 3 unit.log | tr '\n' '|')"
    fi
else
    fail "bench acl: acl_test builds" "$(head -n 5 cc.log | tr '\n' '|' | cut -c1-300)"
fi

# sisr-bench with ACL: linking it is cheap once the object exists
if (cd "$TOP" && make -s BUILD="${SISR_BUILD:-build}" SHARED="$shared" sisr-bench) > make2.log 2>&1; then
    run "$TOP/sisr-bench" --codecs acl --points 3 --out out "$TOP/corpus/bvh/walk.bvh"
    check "bench acl: sisr-bench --codecs acl runs" rc_is 0
    # results.csv: 3 ACL rows, none failed, bytes falling, a pose time in each
    if awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
                $col["codec"] == "acl" { n++; if ($col["failed"] != 0 || !($col["pose_ns"] > 0)) bad = 1;
                                         if (n > 1 && $col["bytes"] >= prev) bad = 1; prev = $col["bytes"] }
                END { exit !(n == 3 && !bad) }' out/results.csv 2> "$T/err"; then
        pass "bench acl: results.csv has 3 ACL rows, bytes falling, decode ns per pose"
    else
        fail "bench acl: results.csv" "$(grep ',acl,' out/results.csv | cut -c1-200 | tr '\n' '|')"
    fi
    check "bench acl: report.md lists acl with its decode ns/pose" \
        grep -qE '^\| acl \| [0-9]+ \| [0-9.]+ \| [0-9.]+ \| [0-9]+ \|' out/report.md
    # --playback: sisr's players and ACL side by side, three timings each
    run "$TOP/sisr-bench" --playback --codecs sisr-fk,acl --points 2 --out play "$TOP/corpus/bvh/walk.bvh"
    check "bench acl: sisr-bench --playback runs" rc_is 0
    if awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
                { n++; if (!($col["play_seq_ns"] > 0 && $col["play_random_ns"] > 0 && $col["play_qt_ns"] > 0)) bad = 1 }
                END { exit !(n == 4 && !bad) }' play/results.csv 2> "$T/err"; then
        pass "bench acl: --playback: every row of sisr-fk and acl has its sequential, random and local-QT ns per pose"
    else
        fail "bench acl: --playback results.csv" "$(cut -c1-200 play/results.csv | tr '\n' '|')"
    fi
    check "bench acl: --playback: report.md has the playback table, two rows per codec" \
        sh -c "[ \$(grep -cE '^\| (sisr-fk|acl) \| [^|]+ \| [0-9]+ \| [0-9.e+-]+ \| [0-9]+ \| [0-9]+ \| [0-9]+ \|\$' play/report.md) = 4 ]"
    check "bench acl: without --playback no playback columns are measured" \
        awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next } $col["play_seq_ns"] != 0 { exit 1 }' out/results.csv
else
    fail "bench acl: make sisr-bench" "$(tail -n 5 make2.log | tr '\n' '|' | cut -c1-300)"
fi
finish
