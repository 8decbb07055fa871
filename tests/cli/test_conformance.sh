#!/bin/sh
# test_conformance.sh - every file of tests/conformance (its README's table): good files
# decode to the named BVH byte for byte and pass -t; bad and unsupported ones exit 1 with
# the named error class and write nothing.  Each file is read as a file (through its index)
# and from a pipe (front to back).
. "$(dirname "$0")/lib/common.sh"

C=$TOP/tests/conformance
fresh conformance
[ -f "$C/README.md" ] || { fail "conformance" "tests/conformance/README.md missing"; finish; }

# the class names of SPEC.md 9, as unsisrz spells them
class_re() {
    case $1 in
        corrupt) echo 'corrupt' ;;
        truncated) echo 'truncated' ;;
        unsupported) echo 'unsupported' ;;
        'not sisr') echo 'not in \.sisr format' ;;
    esac
}

rows=0
grep -E '^\| (good|bad|unsupported)/' "$C/README.md" > rows.txt
while IFS='|' read -r _ file expect output _; do
    file=$(echo "$file" | tr -d ' '); expect=$(echo "$expect" | sed 's/^ *//; s/ *$//')
    output=$(echo "$output" | sed 's/^ *//; s/ *$//')
    rows=$((rows + 1))
    f=$C/$file
    if [ ! -f "$f" ]; then fail "$file" "listed in README.md but missing"; continue; fi
    if [ "$expect" = good ]; then
        run "$SISRZ" -t "$f"
        check "$file: -t passes" rc_is 0
        set -- $output
        if [ $# -eq 1 ]; then
            run "$UNSISRZ" -c "$f"
            check "$file: decodes to $1 byte for byte" sh -c "[ $rc = 0 ] && cmp -s '$T/out' '$C/$1'"
            cat "$f" | "$UNSISRZ" -c > pipe.out 2> "$T/err"; rc=$?
            check "$file: from a pipe too" sh -c "[ $rc = 0 ] && cmp -s pipe.out '$C/$1'"
        else
            for o in "$@"; do # an archive: each clip by its name (the part after the first '.')
                clip=${o#*.}
                run "$UNSISRZ" -c --clip "$clip" "$f"
                check "$file: clip $clip decodes to $o byte for byte" sh -c "[ $rc = 0 ] && cmp -s '$T/out' '$C/$o'"
            done
        fi
        continue
    fi
    re=$(class_re "$expect")
    for how in file pipe; do
        rm -rf d && mkdir d && cp "$f" d/x.sisr
        if [ $how = file ]; then
            run "$UNSISRZ" d/x.sisr
        else
            cat "$f" | "$UNSISRZ" -c > "$T/out" 2> "$T/err"; rc=$?
        fi
        # to a file: nothing may be left; to stdout (as zstd -dc) the caller discards on exit 1
        check "$file ($how): exit 1, '$expect'$([ $how = file ] && echo ', nothing written')" \
            sh -c "[ $rc = 1 ] && grep -qiE '$re' '$T/err' && { [ $how = pipe ] || [ \"\$(ls -A d)\" = x.sisr ]; }"
    done
    run "$SISRZ" -t "$f"
    check "$file: -t refuses it ($expect)" sh -c "[ $rc = 1 ] && grep -qiE '$re' '$T/err'"
done < rows.txt
check "conformance: the README lists files ($rows rows)" test "$rows" -ge 20

# every file in the folder is in the table
for f in "$C"/good/*.sisr "$C"/bad/*.sisr "$C"/unsupported/*.sisr; do
    n=${f#"$C"/}
    grep -q "^| $n |" "$C/README.md" || fail "$n" "in tests/conformance but not in its README"
done

# an unknown optional section is skipped whatever its size: not bounded by --memlimit
run "$UNSISRZ" --memlimit 1M -c "$C/good/optional-section.sisr"
check "good/optional-section.sisr: skipped under --memlimit 1M (1.2 MB section)" sh -c "[ $rc = 0 ] && cmp -s '$T/out' '$C/good/lossy.bvh'"
# a random-access reader trusts the index: --frames must refuse the bad ones too
for f in index-block-at-clip index-block-at-clip-end index-block-past-end; do
    run "$UNSISRZ" --frames 32:40 -c "$C/bad/$f.sisr" # the last block's entry is wrong
    check "bad/$f.sisr: --frames 32:40 refuses it (corrupt)" sh -c "[ $rc = 1 ] && grep -qi corrupt '$T/err'"
done
finish
