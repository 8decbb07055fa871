#!/bin/sh
# test_web.sh - the web build (issue 19) under `make test` when node is there: runs
# tests/web/run.sh (the wasm decoder against unsisrz on every corpus and sample clip,
# SISRLoader against three.js's BVHLoader, the player page in headless Chromium).  `make test`
# builds web/sisr.wasm first when node is found (make web).  SKIPs without node, and under the
# sanitizers (the wasm build is not instrumented: nothing of it would be checked).
. "$(dirname "$0")/lib/common.sh"

if ! command -v node > /dev/null 2>&1; then skip "web" "node not installed"; finish; fi
if [ -n "${SISR_SANITIZED:-}" ]; then skip "web" "built with $SISR_SANITIZED: the wasm build is not instrumented"; finish; fi
if [ ! -f "$TOP/web/sisr.wasm" ]; then
    if [ "$(id -u)" = 0 ]; then fail "web" "web/sisr.wasm missing: make web failed (as root it installs what it needs)"
    else skip "web" "web/sisr.wasm not built (make web needs clang, lld, wasi-libc: run it as root once)"; fi
    finish
fi
mkdir -p "$T/web"
SISR_TMP=$T/web SISRZ=$SISRZ bash "$TOP/tests/web/run.sh"
