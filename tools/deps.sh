#!/bin/sh
# deps.sh - make sure the build and test dependencies are installed (Debian/Ubuntu).
#
# Usage: tools/deps.sh [STAMP]
# Checks pkg-config, xz (corpus tests), the pkg-config modules fftw3 libzstd openblas
# lapacke, and for the benchmark's baselines (built and tested with the rest) liblzma, zlib
# and libzfp (which has no pkg-config file: its header is checked); Debian's python3 with
# numpy, pytest and pip for the Python package's tests (optional: only installed as root).  When something is missing: as root, runs apt-get update and installs the missing
# packages; otherwise stops with the command to run.  On success, touches STAMP (if given) so
# that make runs this once per build directory.
set -eu

# pkg-config module -> Debian package
MODULES="fftw3:libfftw3-dev libzstd:libzstd-dev openblas:libopenblas-dev lapacke:liblapacke-dev liblzma:liblzma-dev zlib:zlib1g-dev"
ALL_PKGS="pkg-config libfftw3-dev libzstd-dev libopenblas-dev liblapacke-dev liblzma-dev zlib1g-dev libzfp-dev xz-utils"

missing_pkgs() {
    out=""
    if command -v pkg-config >/dev/null 2>&1; then
        for m in $MODULES; do
            pkg-config --exists "${m%%:*}" || out="$out ${m#*:}"
        done
    else
        # without pkg-config the modules cannot be checked: ask for all of them
        out=" pkg-config"
        for m in $MODULES; do out="$out ${m#*:}"; done
    fi
    command -v xz >/dev/null 2>&1 || out="$out xz-utils"
    [ -f /usr/include/zfp.h ] || out="$out libzfp-dev"
    echo "${out# }"
}

need=$(missing_pkgs)
if [ -n "$need" ]; then
    echo "deps.sh: missing: $need" >&2
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "deps.sh: installing with apt-get" >&2
        apt-get update
        # shellcheck disable=SC2086 # word splitting of the package list is wanted
        DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $need
        need=$(missing_pkgs)
        if [ -n "$need" ]; then
            echo "deps.sh: still missing after apt-get install: $need" >&2
            exit 1
        fi
    else
        cat >&2 <<MSG
deps.sh: cannot install them (not root, or no apt-get). Run this as root, then make again:

  apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $ALL_PKGS

(or with sudo: sudo apt-get update && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $ALL_PKGS)
MSG
        exit 1
    fi
fi

# The Python package's tests (tests/cli/test_python.sh) run on Debian's python3 with these;
# installed as root, else only named: the C build does not need them.
PY_PKGS="python3-numpy python3-pytest python3-pip python3-setuptools python3-wheel"
if ! /usr/bin/python3 -c 'import setuptools, wheel, numpy, pytest, pip' 2> /dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get > /dev/null 2>&1; then
        echo "deps.sh: installing the Python test packages: $PY_PKGS" >&2
        # shellcheck disable=SC2086
        DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $PY_PKGS ||
            { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $PY_PKGS; } ||
            echo "deps.sh: could not install $PY_PKGS: the Python tests will be skipped" >&2
    else
        echo "deps.sh: the Python package's tests need: apt-get install $PY_PKGS (skipped without)" >&2
    fi
fi

if [ $# -ge 1 ]; then
    mkdir -p "$(dirname "$1")"
    : > "$1"
fi
