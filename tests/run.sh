#!/usr/bin/env bash
# run.sh - build and run every test, count the results (called by `make test`).
#
# 1. tests/lib/*/test_*.c and tests/programs/*/test_*.c (the tree mirrors lib/ and
#    programs/: one test program per module): each is a standalone program (with main()),
#    compiled against libsisr.a (and the programs' libraries) with the build's flags into
#    build/tests/, then run.
# 2. tests/cli/*.sh: each is run with bash and the environment
#      SISRZ UNSISRZ BVHCMP   absolute paths of the programs under test
#      SISR_TMP               a fresh, empty temporary directory for this script
#      SISR_CORPUS_DIR        the unpacked ../shared/corpus/*.tar.xz (unset when absent)
#      SISR_TOP               the repository top (the current directory too)
#      DECODER_ONLY           build/decoder_only (from make check-decoder), if built
# Every test prints lines starting with "PASS ", "FAIL " or "SKIP "; they are counted over
# everything.  A test that exits nonzero (or crashes, or times out) without printing a FAIL
# line counts as one failure named after it; so does a test that prints no result line at all.
# FAIL and SKIP lines are echoed (with V=1, all output).  The last line is
#   N passed, N failed, N skipped
# and the exit status is nonzero if anything failed.
#
# Environment: V=1 verbose; SISR_TEST_TIMEOUT seconds per test program/script (default 240);
# SISR_TEST_JOBS tests at once (default: the number of cores);
# SISR_CC SISR_CFLAGS SISR_LDLIBS SISR_BUILD are set by make (else taken from `make test-env`).
set -u

top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top" || exit 2

if [ -z "${SISR_CFLAGS+x}" ]; then
    eval "$(make -s test-env)" || { echo "run.sh: make test-env failed" >&2; exit 2; }
fi
build=${SISR_BUILD:-build}
timeout_s=${SISR_TEST_TIMEOUT:-240}
verbose=${V:-}

passed=0
failed=0
skipped=0

tmproot=$(mktemp -d "${TMPDIR:-/tmp}/sisr-test.XXXXXX") || exit 2
cleanup() { rm -rf "$tmproot"; }
trap cleanup EXIT
trap 'exit 130' INT TERM

# Count and echo the result lines of one test's output ($2) and its exit status ($3).
tally() {
    local name=$1 log=$2 status=$3 p f s
    p=$(grep -c '^PASS ' "$log")
    f=$(grep -c '^FAIL ' "$log")
    s=$(grep -c '^SKIP ' "$log")
    if [ -n "$verbose" ]; then
        cat "$log"
    else
        grep -E '^(FAIL|SKIP) ' "$log"
    fi
    if [ "$status" -ne 0 ] && [ "$f" -eq 0 ]; then
        local why="exit status $status"
        [ "$status" -eq 124 ] && why="timed out after ${timeout_s}s"
        [ "$status" -gt 128 ] && [ "$status" -ne 124 ] && why="killed by signal $((status - 128))"
        echo "FAIL $name ($why)"
        f=1
    elif [ $((p + f + s)) -eq 0 ]; then
        echo "FAIL $name (printed no PASS/FAIL/SKIP line)"
        f=1
    fi
    if [ "$f" -gt 0 ] && [ -z "$verbose" ]; then
        # the end of the output usually says why
        grep -v -E '^(PASS|FAIL|SKIP) ' "$log" | tail -n 15 | sed "s|^|    $name: |"
    fi
    passed=$((passed + p))
    failed=$((failed + f))
    skipped=$((skipped + s))
}

# ---------------------------------------------------------------- corpus
corpus_src="${SISR_SHARED_CORPUS:-$top/../shared/corpus}"
unset SISR_CORPUS_DIR
if [ -d "$corpus_src" ]; then
    corpus_dir="$tmproot/corpus"
    mkdir -p "$corpus_dir"
    ok=1
    for a in "$corpus_src"/*.tar.xz; do
        [ -e "$a" ] || continue
        if ! tar -xJf "$a" -C "$corpus_dir" 2>"$tmproot/tar.err"; then
            echo "FAIL corpus: cannot unpack $a: $(head -n 3 "$tmproot/tar.err")"
            failed=$((failed + 1))
            ok=0
        fi
    done
    [ $ok = 1 ] && export SISR_CORPUS_DIR="$corpus_dir"
else
    echo "SKIP corpus: ../shared/corpus not found"
    skipped=$((skipped + 1))
fi

export SISR_TOP="$top"
export SISRZ="$top/sisrz" UNSISRZ="$top/unsisrz" BVHCMP="$top/$build/bvhcmp"
if [ -n "${SISR_DECODER_ONLY:-}" ] && [ -x "$SISR_DECODER_ONLY" ]; then
    export DECODER_ONLY="$top/$SISR_DECODER_ONLY"
fi

# Tests run SISR_TEST_JOBS at a time (default: the cores); each has its own log, exit status
# and temporary directory, and the results are counted in a fixed order afterwards, so the
# output does not depend on the number of jobs.  The slowest are listed at the end.
jobs_max=${SISR_TEST_JOBS:-$(nproc 2>/dev/null || echo 1)}
order=()

# run_unit SRC NAME: compile and run one test program (its log, .rc and .secs)
run_unit() {
    local src=$1 name=$2 bin="$build/tests/$2" log="$tmproot/$2.log" t0=$SECONDS
    # shellcheck disable=SC2086 # the flag strings are meant to be split
    if ! $SISR_CC $SISR_CFLAGS -Itests -Itests/lib -o "$bin" "$src" $SISR_LDLIBS >"$log" 2>&1; then
        { head -n 30 "$log" | sed "s|^|    $name: |"; echo "FAIL $name (does not compile)"; } > "$log.cc"
        mv "$log.cc" "$log"
        echo 0 > "$log.rc"
    else
        # in a subshell, so that bash's "Aborted"/"Segmentation fault" note lands in the log too
        (SISR_TMP=$(mktemp -d "$tmproot/$name.XXXXXX") timeout "$timeout_s" "$bin"; exit $?) >"$log" 2>&1
        echo $? > "$log.rc"
    fi
    echo $((SECONDS - t0)) > "$log.secs"
}

# run_cli SCRIPT NAME: one command-line test script
run_cli() {
    local script=$1 log="$tmproot/$2.log" t0=$SECONDS
    (SISR_TMP=$(mktemp -d "$tmproot/cli.XXXXXX") timeout "$timeout_s" bash "$script"; exit $?) \
        >"$log" 2>&1
    echo $? > "$log.rc"
    echo $((SECONDS - t0)) > "$log.secs"
}

throttle() { while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do wait -n; done; }

# ---------------------------------------------------------------- unit tests
mkdir -p "$build/tests"
for src in $(find tests/lib tests/programs -name 'test_*.c' | LC_ALL=C sort); do
    [ -e "$src" ] || continue
    name=$(basename "$src" .c)
    throttle
    run_unit "$src" "$name" &
    order+=("$name:$name")
done

# ---------------------------------------------------------------- command-line tests
# (the longest first, so that the jobs end together)
slow="test_corpus test_fk test_valgrind test_refdec test_model test_archive"
scripts=()
for s in $slow; do [ -e "tests/cli/$s.sh" ] && scripts+=("tests/cli/$s.sh"); done
for script in tests/cli/*.sh; do
    case " $slow " in *" $(basename "$script" .sh) "*) continue ;; esac
    scripts+=("$script")
done
for script in "${scripts[@]}"; do
    [ -e "$script" ] || continue
    base=$(basename "$script" .sh)
    throttle
    run_cli "$script" "cli_$base" &
    order+=("cli/$base:cli_$base")
done
wait

for entry in "${order[@]}"; do
    name=${entry%%:*} file=${entry#*:}
    log="$tmproot/$file.log"
    tally "$name" "$log" "$(cat "$log.rc" 2>/dev/null || echo 1)"
    echo "$(cat "$log.secs" 2>/dev/null || echo 0) $name" >> "$tmproot/times"
done
echo "slowest: $(sort -rn "$tmproot/times" | head -n 5 | awk '{ printf "%s%s %ss", n++ ? ", " : "", $2, $1 }')"

if [ "$skipped" -gt 0 ]; then
    echo "$passed passed, $failed failed, $skipped skipped"
else
    echo "$passed passed, $failed failed"
fi
[ "$failed" -eq 0 ]
