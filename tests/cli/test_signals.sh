#!/bin/sh
# test_signals.sh - interruption (SIGINT/SIGTERM/SIGHUP leave no partial file), a full disk,
# terminal refusals and the progress indicator (under script(1)).
. "$(dirname "$0")/lib/common.sh"

# Background jobs of a non-interactive shell start with SIGINT ignored, and sisrz (like gzip)
# keeps an ignored SIGINT ignored: restore the default for the program under test.
if env --default-signal=INT true 2>/dev/null; then
    DFL="env --default-signal=INT,TERM,HUP"
else
    DFL=
    set -m 2>/dev/null
fi

# wait_for_temp DIR SECONDS: wait until a temporary output file exists in DIR.
wait_for_temp() {
    _i=0
    while [ $_i -lt $(( $2 * 20 )) ]; do
        if ! no_temps "$1"; then return 0; fi
        sleep 0.05
        _i=$((_i + 1))
    done
    return 1
}

# --- signals while the output is being written: the input stalls in a pipe, so the
# temporary certainly exists when the signal arrives, whatever the codec's speed.
gen_bvh "$T/part.bvh" 400
for sig in INT TERM HUP; do
    case $sig in INT) want=130 ;; TERM) want=143 ;; HUP) want=129 ;; esac
    fresh "sig$sig"
    mkfifo feed || { skip "SIG$sig" "mkfifo failed"; continue; }
    $DFL "$SISRZ" -o out.sisr < feed 2> "$T/err" &
    pid=$!
    exec 3> feed
    head -c 20000 "$T/part.bvh" >&3
    if wait_for_temp . 10; then
        kill -s "$sig" "$pid"
        wait "$pid"
        rc=$?
        exec 3>&-
        check "SIG$sig while compressing: exit $want" rc_is "$want"
        check "SIG$sig while compressing: temporary removed" no_temps .
        check "SIG$sig while compressing: no output file" test ! -e out.sisr
    else
        exec 3>&-
        wait "$pid"
        fail "SIG$sig while compressing" "no temporary output file appeared (rc=$?)"
    fi
done

# --- SIGINT during a long compression of a big file
fresh bigint
gen_bvh big.bvh 150000 1
cp big.bvh big.orig
$DFL "$SISRZ" --lossless --rm big.bvh 2> "$T/err" &
pid=$!
if wait_for_temp . 20; then
    sleep 0.1
    kill -s INT "$pid" 2>/dev/null
    wait "$pid"
    rc=$?
    if [ "$rc" = 0 ]; then
        skip "SIGINT during a big compression" "finished before the signal arrived"
    else
        check "SIGINT during a big compression: exit 130" rc_is 130
        check "SIGINT during a big compression: no partial file" sh -c "test ! -e big.sisr && [ \"\$(ls -A | grep -c sisr)\" = 0 ]"
        check "SIGINT during a big compression: input intact despite --rm" cmp -s big.bvh big.orig
    fi
else
    wait "$pid"
    skip "SIGINT during a big compression" "no temporary appeared (rc=$?)"
fi

# --- full disk: a 64 KiB tmpfs
fresh fulldisk
gen_bvh big.bvh 6000 1
cp big.bvh big.orig
mkdir small
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=64k tmpfs small 2>/dev/null; then
    AT_EXIT="$AT_EXIT umount '$T/fulldisk/small' 2>/dev/null;"
    run "$SISRZ" --lossless -o small/big.sisr big.bvh
    check "full disk, compression: exit 1" rc_is 1
    check "full disk, compression: 'No space left on device'" err_has "No space left on device"
    check "full disk, compression: nothing left on the disk" test -z "$(ls -A small)"
    check "full disk, compression: input intact" cmp -s big.bvh big.orig
    run "$SISRZ" --lossless --rm -o small/big.sisr big.bvh
    check "full disk with --rm: input not removed" sh -c "[ $rc = 1 ] && cmp -s big.bvh big.orig"
    "$SISRZ" --lossless -c big.bvh > big.sisr 2>/dev/null
    run "$UNSISRZ" -o small/big.bvh big.sisr
    check "full disk, decompression: exit 1" rc_is 1
    check "full disk, decompression: nothing left on the disk" test -z "$(ls -A small)"
    check "full disk, decompression: input intact" test -s big.sisr
    gen_bvh smooth.bvh 1500
    "$SISRZ" -c smooth.bvh > big.sisr 2>/dev/null
    cp big.sisr small/ 2>/dev/null || true
    if [ -s small/big.sisr ] && cmp -s small/big.sisr big.sisr; then
        run "$UNSISRZ" --rm small/big.sisr
        check "full disk, unsisrz --rm in place: exit 1, .sisr kept" sh -c "[ $rc = 1 ] && cmp -s small/big.sisr big.sisr && [ \"\$(ls -A small)\" = big.sisr ]"
    else
        skip "full disk, unsisrz --rm in place" "the .sisr does not fit in 64 KiB"
    fi
    rm -f small/big.sisr
    umount small
else
    skip "full disk" "needs root and permission to mount a tmpfs"
fi

# --- terminals, through script(1)
fresh tty
tiny_bvh a.bvh
"$SISRZ" -c a.bvh > a.sisr 2>/dev/null
if have script && script -qec true /dev/null < /dev/null > /dev/null 2>&1; then
    # tty CMD: run CMD (a shell command line) with stdin, stdout and stderr on a terminal
    on_tty() { script -qec "$1" /dev/null < /dev/null > "$T/err" 2>&1; rc=$?; }
    on_tty "'$SISRZ' < a.bvh"
    check "compressing stdin to a terminal: exit 1" rc_is 1
    check "compressing stdin to a terminal: message" err_has "sisrz: compressed data not written to a terminal. Use -f to force compression."
    on_tty "'$SISRZ' -c a.bvh"
    check "compressing -c FILE to a terminal: refused" sh -c "[ $rc = 1 ] && grep -q 'not written to a terminal' '$T/err'"
    on_tty "'$SISRZ' -f -c a.bvh"
    check "-f forces compressed output to a terminal" rc_is 0
    on_tty "'$UNSISRZ'"
    check "decompressing a terminal: exit 1" rc_is 1
    check "decompressing a terminal: message" err_has "compressed data not read from a terminal. Use -f to force decompression."
    on_tty "'$UNSISRZ' -c a.sisr"
    check "decompressed output to a terminal is allowed" sh -c "[ $rc = 0 ] && grep -q HIERARCHY '$T/err'"
    rm -f a.sisr
    on_tty "'$SISRZ' a.bvh"
    check "compressing a file to a file on a terminal" sh -c "[ $rc = 0 ] && test -s a.sisr"
    gen_bvh big.bvh 30000
    on_tty "'$SISRZ' -c big.bvh > big.sisr"
    check "progress indicator on a terminal for a 5 MB input" sh -c "grep -q 'big.bvh: *[0-9]*%' '$T/err'"
    check "progress indicator: output still valid" sh -c "[ $rc = 0 ] && '$SISRZ' -t big.sisr 2>'$T/err'"
    on_tty "'$SISRZ' -q -c big.bvh > big.sisr"
    check "-q: no progress indicator" sh -c "! grep -q '%' '$T/err'"
    run "$SISRZ" -c big.bvh
    check "no progress indicator when stderr is not a terminal" test ! -s "$T/err"
else
    skip "terminal checks" "script(1) from util-linux not available"
fi

finish
