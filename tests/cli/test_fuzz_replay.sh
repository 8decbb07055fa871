#!/bin/sh
# test_fuzz_replay.sh - every fuzz target (fuzz/fuzz_*.c) built without libFuzzer
# (fuzz/replay.c) and run on its saved seeds (fuzz/seeds/TARGET) and on every crash
# reproducer ever saved (fuzz/crashes/TARGET-*): none may crash, hang or trip the target's
# own checks (the round trip aborts when a promise is broken).  `make fuzz` finds new inputs.
. "$(dirname "$0")/lib/common.sh"

fresh fuzz
: "${SISR_CC:=cc}"
for src in "$TOP"/fuzz/fuzz_*.c; do
    t=$(basename "$src" .c)
    t=${t#fuzz_}
    # shellcheck disable=SC2086
    # (from the top: the flags and libraries are relative to it)
    if ! (cd "$TOP" && $SISR_CC $SISR_CFLAGS -Ifuzz -o "$T/fuzz/replay_$t" "fuzz/fuzz_$t.c" fuzz/replay.c $SISR_LDLIBS) 2> err; then
        fail "fuzz $t: build the replay driver" "$(tr '\n' '|' < err | cut -c1-300)"
        continue
    fi
    set -- "$TOP/fuzz/seeds/$t"
    for c in "$TOP"/fuzz/crashes/"$t"-*; do [ -e "$c" ] && set -- "$@" "$c"; done
    if timeout 120 "./replay_$t" "$@" > out 2> err; then
        pass "fuzz $t: $(cat out) (seeds and crash reproducers) without a failure"
    else
        fail "fuzz $t: replay" "status $?: $(tr '\n' '|' < err | cut -c1-300)"
    fi
done
finish
