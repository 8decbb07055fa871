#!/bin/sh
# tsan.sh TREE TEST.c... - make tsan: in TREE (a copy of the repository) the library and each
# test program built with ThreadSanitizer, then run; a race report, a FAIL line or a crash
# fails.  The tests named in the Makefile are the ones that run threads: players of one
# archive sampled from four threads at once (test_player.c), blocks coded and decoded in
# threads and archives read while they are (test_archive.c).
set -eu
tree=$1
shift
cd "$tree"
SAN='-g -O1 -fsanitize=thread'
make -s all CFLAGS="$SAN" LDFLAGS=-fsanitize=thread > /dev/null
eval "$(make -s test-env CFLAGS="$SAN" LDFLAGS=-fsanitize=thread)"
status=0
for t in "$@"; do
    bin=build/tsan-$(basename "$t" .c)
    # shellcheck disable=SC2086 # the flags are words
    $SISR_CC $SISR_CFLAGS -fsanitize=thread -Itests -Itests/lib -o "$bin" "$t" $SISR_LDLIBS -fsanitize=thread
    if TSAN_OPTIONS=halt_on_error=1:exitcode=66 "./$bin" > "$bin.log" 2>&1 && ! grep -q '^FAIL' "$bin.log"; then
        echo "tsan: $t: $(grep -c '^PASS' "$bin.log") passed, no race"
    else
        echo "tsan: $t FAILED:"
        grep -E '^FAIL|WARNING: ThreadSanitizer|^    #[0-9]' "$bin.log" | head -n 40
        status=1
    fi
done
exit $status
