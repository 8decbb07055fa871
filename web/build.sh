#!/bin/sh
# web/build.sh - `make web`: the decoder in WebAssembly, web/sisr.wasm (issue 19).
#
# Usage: web/build.sh BUILD_DIR SOURCES...   (the Makefile passes build and the decoder-only
# sources, DEC_SRC: what `make check-decoder` proves needs no encoder, FFTW or BLAS)
#
# 1. The tools, from Debian: clang, lld, wasi-libc, libclang-rt-14-dev-wasm32 (installed with
#    apt-get when root and missing).
# 2. zstd's decompressor, which the decoder needs for the skeleton text, compiled from
#    Debian's source package of libzstd (the same version as the system's libzstd1): apt-get
#    source through a private apt configuration under BUILD/web/apt (a deb-src entry for the
#    Debian archive the system uses, its own lists and cache; the system's sources are not
#    touched).  Only the verified source tarball is fetched, no binary.  Why not an npm zstd
#    decoder in JS: the C decoder then stays whole (its zstd calls, limits and error classes
#    as in every other build), one file to load, nothing between the two.
# 3. The decoder's C sources, zstd's lib/common and lib/decompress, and web/src/sisr_web.c
#    (the exports web/sisr.js calls), for wasm32-wasi as a reactor (no main), one thread
#    (web/compat/pthread.h), into web/sisr.wasm.
set -eu
BUILD=$1
shift
TOP=$(cd "$(dirname "$0")/.." && pwd)
OUT=$TOP/web/sisr.wasm
W=$TOP/$BUILD/web
mkdir -p "$W"

need=""
command -v clang > /dev/null 2>&1 || need="$need clang"
command -v wasm-ld > /dev/null 2>&1 || need="$need lld"
[ -f /usr/lib/wasm32-wasi/libc.a ] || need="$need wasi-libc"
ls /usr/lib/llvm-*/lib/clang/*/lib/wasi/libclang_rt.builtins-wasm32.a > /dev/null 2>&1 ||
    need="$need libclang-rt-14-dev-wasm32"
if [ -n "$need" ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get > /dev/null 2>&1; then
        echo "web: apt-get install$need"
        # shellcheck disable=SC2086
        DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $need > "$W/apt.log" 2>&1 ||
            { apt-get update > "$W/apt.log" 2>&1 &&
              DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $need >> "$W/apt.log" 2>&1; } ||
            { echo "web: apt-get install$need failed (see $W/apt.log)" >&2; exit 1; }
    else
        echo "web: missing:$need (as root: apt-get install$need)" >&2
        exit 1
    fi
fi

# ---- zstd's decompressor from Debian's source package
Z=$(ls -d "$W"/zstd/zstd-*/lib 2>/dev/null | head -n 1 || true)
if [ -z "$Z" ]; then
    A=$W/apt
    rm -rf "$A" "$W/zstd"
    mkdir -p "$A/sources.list.d" "$A/state/lists/partial" "$A/cache/archives/partial" "$W/zstd"
    # the system's first Debian archive (deb822 or one-line format), as deb-src
    if [ -f /etc/apt/sources.list.d/debian.sources ]; then
        awk 'BEGIN { RS = ""; FS = "\n" } NR == 1 { for (i = 1; i <= NF; i++)
             print ($i ~ /^Types:/ ? "Types: deb-src" : $i) }' \
            /etc/apt/sources.list.d/debian.sources > "$A/sources.list.d/src.sources"
    else
        grep -m 1 '^deb ' /etc/apt/sources.list | sed 's/^deb /deb-src /' > "$A/sources.list.d/src.list"
    fi
    O="-o Dir::Etc::SourceList=/dev/null -o Dir::Etc::SourceParts=$A/sources.list.d -o Dir::State=$A/state -o Dir::Cache=$A/cache -o Debug::NoLocking=1"
    echo "web: fetching Debian's libzstd source package (private apt configuration in $BUILD/web/apt)"
    # shellcheck disable=SC2086
    apt-get $O update > "$W/apt-src.log" 2>&1 &&
        (cd "$W/zstd" && apt-get $O source --download-only libzstd >> "$W/apt-src.log" 2>&1) ||
        { echo "web: apt-get source libzstd failed (see $W/apt-src.log)" >&2; exit 1; }
    (cd "$W/zstd" && tar -xf "$(ls libzstd_*.orig.tar.* | grep -v "\.asc$" | head -n 1)") || { echo "web: cannot unpack the zstd source" >&2; exit 1; }
    Z=$(ls -d "$W"/zstd/zstd-*/lib | head -n 1)
fi

ZSRC="$Z/common/entropy_common.c $Z/common/error_private.c $Z/common/fse_decompress.c
      $Z/common/xxhash.c $Z/common/zstd_common.c $Z/common/debug.c
      $Z/decompress/huf_decompress.c $Z/decompress/zstd_ddict.c $Z/decompress/zstd_decompress.c
      $Z/decompress/zstd_decompress_block.c"
cd "$TOP"
# -Dtmpfile=...: see sisr_web_no_tmpfile in web/src/sisr_web.c
# shellcheck disable=SC2086
clang --target=wasm32-wasi --sysroot=/usr -std=c11 -O2 -ffp-contract=off -DNDEBUG \
    -DZSTD_DISABLE_ASM -DZSTD_LEGACY_SUPPORT=0 -Dtmpfile=sisr_web_no_tmpfile \
    -Wall -Wno-deprecated-declarations \
    -Iweb/compat -Iinclude -Ilib/common -Ilib/bvh -Ilib/decompress -Ilib/archive -I"$Z" \
    -mexec-model=reactor -Wl,-z,stack-size=1048576 -Wl,--strip-debug \
    -o "$OUT.tmp" "$@" web/src/sisr_web.c $ZSRC -lm
mv "$OUT.tmp" "$OUT"
echo "web: $OUT ($(wc -c < "$OUT") bytes, $(gzip -9 -n -c "$OUT" | wc -c) with gzip -9 -n; zstd $(basename "$(dirname "$Z")"))"
