#!/bin/sh
# test_python.sh - libsisr.so and the Python package (python/, issue 18):
#   - libsisr.so: its soname is libsisr.so.0.MINOR (include/sisr.h's version), it exports
#     exactly the functions include/sisr.h and sisr_experimental.h declare (the static inline
#     ones aside), and a program linked against it (tests/decoder_only.c) decodes a file;
#   - `pip install --no-index ./python` works offline (here into a --target directory, so
#     the system's site-packages are not touched) and the installed package loads the
#     library it bundles, from outside the source tree;
#   - `make install DESTDIR=...`: the library and its links, sisr.pc, and the Python package,
#     which imports and loads the installed library by its soname;
#   - python/tests (pytest): values against unsisrz's text, ranges, archives, quaternions and
#     FK against the tests' own conversions, compression bounds, every error path, threads,
#     no leak; each pytest result is one PASS/FAIL/SKIP line here.
# Needs Debian's python3 with numpy and pytest (tools/deps.sh installs python3-numpy,
# python3-pytest, python3-pip when root); SKIPs without them.  Under the sanitizers only the
# soname is checked: an instrumented libsisr.so exports the sanitizer's hooks and cannot be
# loaded into an uninstrumented program or interpreter (the C tests cover the same library
# code there).
. "$(dirname "$0")/lib/common.sh"

fresh python
VERSION=$(sed -n 's/^#define SISR_VERSION_STRING "\(.*\)"/\1/p' "$TOP/include/sisr.h")
MINOR=$(echo "$VERSION" | cut -d. -f2)
SO=$TOP/libsisr.so.$VERSION

# ---- the shared library
if [ ! -f "$SO" ]; then
    fail "libsisr.so" "$SO not built"
else
    soname=$(readelf -d "$SO" | sed -n 's/.*Library soname: \[\(.*\)\].*/\1/p')
    check "libsisr.so: soname libsisr.so.0.$MINOR" test "$soname" = "libsisr.so.0.$MINOR"
fi
if [ -n "${SISR_SANITIZED:-}" ]; then
    # an instrumented library exports the sanitizer's hooks and must not be loaded after
    # the sanitizer's runtime
    skip "libsisr.so: exports, a program linked against it, python" "built with $SISR_SANITIZED"
    finish
fi
if [ -f "$SO" ]; then
    nm -D --defined-only "$SO" | awk '$2 == "T" || $2 == "D" || $2 == "B" || $2 == "R" { print $3 }' | sort > exported
    # declared: every sisr_ name followed by "(" at the start of a declaration, minus inline ones
    grep -h '^SISR_API' "$TOP/include/sisr.h" "$TOP/include/sisr_experimental.h" |
        sed 's/(.*//; s/.*[ *]\(sisr_[a-z0-9_]*\)$/\1/' | sort > declared
    if cmp -s exported declared; then
        pass "libsisr.so: exports exactly the $(wc -l < declared) declared functions"
    else
        fail "libsisr.so: exports" "$(diff declared exported | head -n 8 | tr '\n' ' ')"
    fi
    if [ -n "${SISR_CC:-}" ] && $SISR_CC -std=c11 -I"$TOP/include" -o dec_so "$TOP/tests/decoder_only.c" \
           -L"$TOP" -l:libsisr.so.$VERSION -Wl,-rpath,"$TOP" 2> "$T/err"; then
        runin "$TOP/tests/conformance/good/lossy.sisr" ./dec_so
        if [ "$rc" = 0 ] && cmp -s "$T/out" "$TOP/tests/conformance/good/lossy.bvh"; then
            pass "libsisr.so: a program linked against it decodes a file"
        else fail "libsisr.so: a program linked against it" "$(detail)"; fi
    else
        skip "libsisr.so: link a program" "no SISR_CC, or it failed: $(tr '\n' ' ' < "$T/err" | cut -c1-200)"
    fi
fi

# ---- the Python package
PY=/usr/bin/python3
[ -x "$PY" ] || PY=$(command -v python3)
if ! "$PY" -c 'import numpy, pytest' 2> /dev/null; then
    skip "python" "$PY has no numpy or pytest (apt-get install python3-numpy python3-pytest)"
    finish
fi

if "$PY" -m pip --version > /dev/null 2>&1; then
    # the build happens in the tree (python/build, python/sisr.egg-info: ignored by git)
    run "$PY" -m pip install --no-index --no-deps --no-cache-dir --target "$T/site" "$TOP/python"
    if [ "$rc" = 0 ] && ls "$T/site/sisr/libsisr.so.$VERSION" > /dev/null 2>&1; then
        pass "pip install --no-index ./python (offline), the library bundled"
        (cd "$T" && env -u SISR_LIBRARY PYTHONPATH="$T/site" "$PY" -c "
import sisr
a = sisr.open('$TOP/tests/conformance/good/lossy.sisr')
assert a.clips[0].channels().shape[0] == a.clips[0].info.frames
assert sisr._lib.lib._name.startswith('$T/site/'), sisr._lib.lib._name
print(sisr.__version__)") > "$T/out" 2> "$T/err"
        rc=$?
        if [ "$rc" = 0 ] && grep -qx "$VERSION" "$T/out"; then pass "the installed package reads a file with its own library"
        else fail "the installed package" "$(detail)"; fi
    else
        fail "pip install ./python" "$(detail)"
    fi
else
    skip "pip install ./python" "$PY has no pip (apt-get install python3-pip)"
fi

# make install (into a DESTDIR): the library, its links, sisr.pc and the Python package, which
# then loads the installed library by its soname (no SISR_LIBRARY), from outside the tree
if (cd "$TOP" && env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -s install DESTDIR="$T/inst" \
        PREFIX=/usr/local) > "$T/install.log" 2>&1; then
    L=$T/inst/usr/local/lib
    P=$(ls -d "$L"/python3*/dist-packages 2> /dev/null | head -n 1)
    if [ -f "$L/libsisr.so.$VERSION" ] && [ "$(readlink "$L/libsisr.so.0.$MINOR")" = "libsisr.so.$VERSION" ] &&
       [ -L "$L/libsisr.so" ] && grep -q "^Version: $VERSION" "$L/pkgconfig/sisr.pc" && [ -f "$P/sisr/_lib.py" ] &&
       (cd "$T" && env -u SISR_LIBRARY LD_LIBRARY_PATH="$L" PYTHONPATH="$P" "$PY" -c "
import sisr
print(sisr.open('$TOP/tests/conformance/good/lossy.sisr').clips[0].channels().shape)
assert sisr._lib.lib._name == 'libsisr.so.0.$MINOR', sisr._lib.lib._name") > "$T/out" 2> "$T/err"; then
        pass "make install: the library, its links, sisr.pc, the Python package loading it by soname ($(cat "$T/out"))"
    else
        fail "make install" "$(ls -R "$T/inst" | tr '\n' ' ' | cut -c1-200) $(detail)"
    fi
else
    fail "make install" "$(tail -n 5 "$T/install.log" | tr '\n' ' ')"
fi

cd "$TOP" || exit 1
SISR_LIBRARY=$SO PYTHONPATH=$TOP/python SISRZ=$SISRZ SISR_TOP=$TOP \
    "$PY" -m pytest -q -rA -p no:cacheprovider --basetemp="$T/pytest" python/tests > "$T/pytest.log" 2>&1
prc=$?
# the short summary: "PASSED python/tests/test_sisr.py::test_x[...]"
sed -n 's/^PASSED \(.*\)/PASS python: \1/p; s/^FAILED \([^ ]*\).*/FAIL python: \1: see below/p; s/^SKIPPED \[[0-9]*\] \(.*\)/SKIP python: \1/p; s/^ERROR \([^ ]*\).*/FAIL python: \1 (error)/p' "$T/pytest.log"
if [ "$prc" != 0 ]; then
    grep -E '^(E |>|FAILED|ERROR)' "$T/pytest.log" | head -n 40
    grep -q '^\(FAILED\|ERROR\)' "$T/pytest.log" || fail "python: pytest" "exit $prc: $(tail -n 5 "$T/pytest.log" | tr '\n' ' ')"
    FAILED=1
fi
finish
