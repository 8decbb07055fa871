#!/bin/sh
# test_fk.sh - the world-space bound (--max-fk-error, SPEC.md 10.1) on every real clip (every
# .bvh under $SISR_CORPUS_DIR) and every sample clip of the repository, checked by the
# independent checker $BVHCMP (its own forward kinematics, no code shared with the encoder):
#   - --max-fk-error 1cm, through the unit sisrz guesses (the bound in file units read back
#     from sisrz -lv, and that unit checked against the guess rule where the clip's is known);
#   - --max-fk-error 0.2 in file units;
#   every joint and End Site of every frame within the bound.  Then, on a few clips: both a
#   world-space and an angle bound (both hold), --units, the same bytes for any thread count,
#   sisrz -l, a clip of no frames, and bad values (exit 1, no output).
. "$(dirname "$0")/lib/common.sh"

fresh fk

case ${BVHCMP:-} in
'' | *.sh) BVHCMP=$TOP/${SISR_BUILD:-build}/bvhcmp ;;
esac
if [ ! -x "$BVHCMP" ]; then
    skip "world-space bound" "no checker $BVHCMP"
    finish
fi

oneline() { tr '\n' '|' < "$1" | cut -c1-300; }

# the bound in file units that a file promises (sisrz -lv)
fk_units() { "$SISRZ" -lv "$1" | sed -n 's/.*world space: .* within \([^ ]*\) units.*/\1/p'; }

# check FILE LABEL SISRZ-OPTIONS... : compress, decompress, every point within the promised bound
check() {
    f=$1 name=$2
    shift 2
    "$SISRZ" "$@" -c "$f" > k.sisr 2> err1
    rc1=$?
    "$UNSISRZ" -c k.sisr > k.bvh 2> err2
    rc2=$?
    d=$(fk_units k.sisr)
    if [ $rc1 != 0 ] || [ $rc2 != 0 ] || [ -z "$d" ]; then
        fail "$name: $* within the bound" "sisrz rc=$rc1 unsisrz rc=$rc2 bound '$d': $(cat err1 err2 | tr '\n' '|' | cut -c1-300)"
        return
    fi
    "$BVHCMP" --max-fk "$d" "$f" k.bvh > cmp.out 2>&1
    if [ $? = 0 ]; then
        pass "$name: $* keeps every point within $d units ($(sed -n 's/.*\(max_fk=[^ ]*\).*/\1/p' cmp.out), $(wc -c < k.sisr) B)"
    else
        fail "$name: $* keeps every point within $d units" "$(oneline cmp.out)"
    fi
}

clips=$T/clips
: > "$clips"
for f in "$TOP"/corpus/bvh/*.bvh; do [ -e "$f" ] && echo "$f" >> "$clips"; done
if [ -n "${SISR_CORPUS_DIR:-}" ] && [ -d "$SISR_CORPUS_DIR" ]; then
    find "$SISR_CORPUS_DIR" -iname '*.bvh' -type f | LC_ALL=C sort >> "$clips"
else
    skip "real clips" "SISR_CORPUS_DIR not set"
fi
while read -r f; do
    name=${f#"${SISR_CORPUS_DIR:-/nonexistent}"/}
    name=${name#"$TOP"/}
    check "$f" "$name" --max-fk-error 1cm < /dev/null
    # the unit: 1 cm over the file's unit, which the guess rule gives for the clips whose unit
    # is known (cm: CMU Daz/iClone and Bandai-Namco rigs; "CMU units" of 1/0.45 in: MotionBuilder)
    want=
    case $name in
    cmu_daz/* | cmu_iclone/* | bandai*) want=1 ;;
    cmu_mb*) want=$(awk 'BEGIN { printf "%.6g", 0.45 / 2.54 }') ;;
    esac
    if [ -n "$want" ]; then
        got=$(fk_units k.sisr)
        if awk -v a="$got" -v b="$want" 'BEGIN { exit !(a > 0 && (a - b) / b < 1e-5 && (b - a) / b < 1e-5) }'; then
            pass "$name: 1cm is $got units (the clip's unit guessed right)"
        else
            fail "$name: 1cm is $want units" "sisrz -lv says $got"
        fi
    fi
    check "$f" "$name" --max-fk-error 0.2 < /dev/null
done < "$clips"
pass "clips checked: $(wc -l < "$clips" | tr -d ' ')"

# ---- a few clips: combined bounds, --units, threads, -l, bad values
f=$(grep -m 1 -e 'cmu_daz/02_04' -e 'walk' "$clips")
[ -n "$f" ] || f=$(head -n 1 "$clips")

"$SISRZ" --max-fk-error 1cm --max-error 0.3 -c "$f" > both.sisr && "$UNSISRZ" -c both.sisr > both.bvh
d=$(fk_units both.sisr)
if "$BVHCMP" --max-fk "$d" --max-rot 0.3 "$f" both.bvh > cmp.out 2>&1; then
    pass "--max-fk-error 1cm --max-error 0.3: both hold ($(sed -n 's/.*\(max_rot=[^ ]*\).*\(max_fk=[^ ]*\).*/\1 \2/p' cmp.out))"
else
    fail "--max-fk-error 1cm --max-error 0.3: both hold" "$(oneline cmp.out)"
fi

"$SISRZ" --max-fk-error 1cm --units 2cm -c "$f" > u.sisr
if [ "$(fk_units u.sisr)" = 0.5 ] && "$SISRZ" -lv u.sisr | grep -q 'length unit: *2 cm (given with --units)'; then
    pass "--units 2cm: 1cm is 0.5 units, shown as given"
else
    fail "--units 2cm: 1cm is 0.5 units" "$("$SISRZ" -lv u.sisr | tr '\n' '|')"
fi
"$SISRZ" --max-fk-error 10mm --units cm -c "$f" > mm.sisr
"$SISRZ" --max-fk-error 1 --units cm -c "$f" > one.sisr
if [ "$(fk_units mm.sisr)" = 1 ] && [ "$(fk_units one.sisr)" = 1 ] && cmp -s mm.sisr one.sisr; then
    pass "--max-fk-error 10mm with --units cm is 1 unit (the same file)"
else
    fail "--max-fk-error 10mm with --units cm is 1 unit" "$(fk_units mm.sisr) vs $(fk_units one.sisr)"
fi

"$SISRZ" --max-fk-error 1cm -T 1 -c "$f" > t1.sisr
"$SISRZ" --max-fk-error 1cm -T 2 --block-frames 64 -c "$f" > t2.sisr
"$SISRZ" --max-fk-error 1cm -T 1 --block-frames 64 -c "$f" > t3.sisr
if cmp -s t2.sisr t3.sisr && "$UNSISRZ" -c t2.sisr > t2.bvh &&
    "$BVHCMP" --max-fk "$(fk_units t2.sisr)" "$f" t2.bvh > /dev/null; then
    pass "--max-fk-error, blocks of 64 frames: the same bytes with 1 and 2 threads, within the bound"
else
    fail "--max-fk-error, blocks of 64 frames: the same bytes with 1 and 2 threads" "$(cmp t2.sisr t3.sisr 2>&1)"
fi

if "$SISRZ" -l t1.sisr | grep -q 'fk 1 cm (unit guessed)'; then
    pass "sisrz -l shows the world-space bound and that the unit was guessed"
else
    fail "sisrz -l shows the world-space bound" "$("$SISRZ" -l t1.sisr | tr '\n' '|')"
fi

# a clip of no frames (found by fuzz_roundtrip: the rest pose's levers read one static zero
# as every channel; under make asan that overflow is fatal): a round trip to the same text,
# also under a mean-error target
awk '/^MOTION/ { print; print "Frames: 0"; getline; getline; print; exit } { print }' "$f" > empty.bvh
for o in "--max-fk-error 1cm" "--max-fk-error 0.5 --mean-error 0.1"; do
    # shellcheck disable=SC2086
    "$SISRZ" $o -c empty.bvh > e.sisr 2> err && "$UNSISRZ" -c e.sisr > e.bvh 2>> err
    rc=$?
    if [ $rc = 0 ] && cmp -s empty.bvh e.bvh; then
        pass "a clip of 0 frames with $o: the same text back"
    else
        fail "a clip of 0 frames with $o: the same text back" "rc=$rc $(oneline err)"
    fi
done

cp "$f" bad.bvh
for v in 0 -1 nan inf 1km 1e999 '' abc 1cmx; do
    "$SISRZ" --max-fk-error "$v" bad.bvh > out 2> err
    rc=$?
    if [ $rc = 1 ] && [ ! -e bad.bvh.sisr ] && grep -q 'invalid value for --max-fk-error' err; then
        pass "--max-fk-error '$v': exit 1, a clear error, no output"
    else
        fail "--max-fk-error '$v': exit 1, a clear error, no output" "rc=$rc $(oneline err)"
    fi
    rm -f bad.bvh.sisr
done
for v in 0 -2cm furlong 2furlong ''; do
    "$SISRZ" --max-fk-error 1cm --units "$v" bad.bvh > out 2> err
    rc=$?
    if [ $rc = 1 ] && [ ! -e bad.bvh.sisr ] && grep -q 'invalid value for --units' err; then
        pass "--units '$v': exit 1, a clear error, no output"
    else
        fail "--units '$v': exit 1, a clear error, no output" "rc=$rc $(oneline err)"
    fi
    rm -f bad.bvh.sisr
done

finish
