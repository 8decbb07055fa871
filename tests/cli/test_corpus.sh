#!/bin/sh
# test_corpus.sh - every real clip (every .bvh under $SISR_CORPUS_DIR) and every sample clip of
# the repository (corpus/bvh/*.bvh), through the whole codec:
#   - lossless: sisrz --lossless | unsisrz is byte-exact (cmp);
#   - three lossy bounds (rotation deg / position units 0.05/0.01, 0.5/0.1, 2/0.5): the
#     decoded clip is within them, checked by the independent checker $BVHCMP;
#   - determinism: compressing twice gives the same bytes (default level and --lossless);
#   - sisrz -t accepts the lossless and the default-level file.
# One PASS/FAIL line per clip and check.  Runs in well under a minute on 2 cores.
. "$(dirname "$0")/lib/common.sh"

fresh corpus

# common.sh falls back to tests/cli/bvhcmp.sh (the checker's own test, which ignores its
# arguments) when BVHCMP is unset: use the checker binary instead.
case ${BVHCMP:-} in
'' | *.sh) BVHCMP=$TOP/${SISR_BUILD:-build}/bvhcmp ;;
esac
have_bvhcmp=0
if [ -n "${BVHCMP:-}" ] && [ -x "$BVHCMP" ]; then have_bvhcmp=1; fi

# one line of a file, shortened, for a FAIL detail
oneline() { tr '\n' '|' < "$1" | cut -c1-300; }

# clip FILE LABEL
clip() {
    f=$1 name=$2

    # --- lossless, byte-exact
    "$SISRZ" --lossless -c "$f" > l1.sisr 2> err1
    rc1=$?
    "$UNSISRZ" -c l1.sisr > l1.bvh 2> err2
    rc2=$?
    cmp l1.bvh "$f" > cmp.out 2>&1
    rcc=$?
    if [ $rc1 = 0 ] && [ $rc2 = 0 ] && [ $rcc = 0 ]; then
        pass "$name: lossless round trip byte-exact"
    else
        fail "$name: lossless round trip byte-exact" \
            "sisrz rc=$rc1 unsisrz rc=$rc2 cmp: $(oneline cmp.out) stderr: $(cat err1 err2 | tr '\n' '|' | cut -c1-300)"
    fi

    # --- three lossy bounds
    if [ $have_bvhcmp = 1 ]; then
        for b in "0.05 0.01" "0.5 0.1" "2 0.5"; do
            set -- $b
            "$SISRZ" --max-error "$1" --max-pos-error "$2" -c "$f" > e.sisr 2> err1
            rc1=$?
            "$UNSISRZ" -c e.sisr > e.bvh 2> err2
            rc2=$?
            "$BVHCMP" --max-rot "$1" --max-pos "$2" "$f" e.bvh > cmp.out 2>&1
            rc3=$?
            if [ $rc1 = 0 ] && [ $rc2 = 0 ] && [ $rc3 = 0 ]; then
                pass "$name: --max-error $1 --max-pos-error $2 within bounds ($(head -n 1 cmp.out | awk '{print $3, $5}'))"
            else
                fail "$name: --max-error $1 --max-pos-error $2 within bounds" \
                    "sisrz rc=$rc1 unsisrz rc=$rc2 bvhcmp rc=$rc3: $(oneline cmp.out) $(cat err1 err2 | tr '\n' '|' | cut -c1-200)"
            fi
        done
    else
        skip "$name: lossy bounds" "BVHCMP not set"
    fi

    # --- determinism (default level and --lossless)
    "$SISRZ" -c "$f" > d1.sisr 2>/dev/null
    rd1=$?
    "$SISRZ" -c "$f" > d2.sisr 2>/dev/null
    rd2=$?
    "$SISRZ" --lossless -c "$f" > l2.sisr 2>/dev/null
    rl2=$?
    why=
    [ $rd1 = 0 ] && [ $rd2 = 0 ] && [ $rl2 = 0 ] || why="sisrz failed (rc $rd1 $rd2 $rl2); "
    cmp -s d1.sisr d2.sisr || why="${why}default level differs: $(cmp d1.sisr d2.sisr 2>&1 | head -n 1); "
    cmp -s l1.sisr l2.sisr || why="${why}--lossless differs: $(cmp l1.sisr l2.sisr 2>&1 | head -n 1)"
    if [ -z "$why" ]; then
        pass "$name: compression is deterministic (default, --lossless)"
    else
        fail "$name: compression is deterministic (default, --lossless)" "$why"
    fi

    # --- sisrz -t
    "$SISRZ" -t l1.sisr > /dev/null 2> err1
    rt1=$?
    "$SISRZ" -t d1.sisr > /dev/null 2> err2
    rt2=$?
    if [ $rt1 = 0 ] && [ $rt2 = 0 ]; then
        pass "$name: sisrz -t accepts the lossless and default files"
    else
        fail "$name: sisrz -t accepts the lossless and default files" \
            "rc lossless=$rt1 default=$rt2: $(cat err1 err2 | tr '\n' '|' | cut -c1-300)"
    fi
}

n=0
for f in "$TOP"/corpus/bvh/*.bvh; do
    [ -e "$f" ] || continue
    clip "$f" "corpus/bvh/$(basename "$f")"
    n=$((n + 1))
done
[ $n = 0 ] && fail "corpus/bvh clips" "no $TOP/corpus/bvh/*.bvh found"

if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -d "$SISR_CORPUS_DIR" ]; then
    find "$SISR_CORPUS_DIR" -iname '*.bvh' -type f | LC_ALL=C sort > "$T/real"
    while read -r f; do
        clip "$f" "real ${f#"$SISR_CORPUS_DIR"/}" < /dev/null
    done < "$T/real"
    if [ -s "$T/real" ]; then
        pass "real clips: $(wc -l < "$T/real" | tr -d ' ') clips checked"
    else
        fail "real clips" "no *.bvh under SISR_CORPUS_DIR=$SISR_CORPUS_DIR"
    fi
else
    skip "real clips" "SISR_CORPUS_DIR not set"
fi

finish
