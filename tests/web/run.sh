#!/usr/bin/env bash
# tests/web/run.sh - `make test-web` (and `make test` when node is there): the decoder in
# WebAssembly and what is built on it, against unsisrz and three.js.
#   decode   tests/web/decode.mjs: every corpus clip (../shared/corpus, when there) and every
#            sample clip at the default bound, the sample clips at --max-fk-error 1cm and
#            lossless, frame ranges, an archive's clips by name and its listing: the numbers
#            of unsisrz's text exactly (as float32), and its text byte for byte; the 'world'
#            and 'local_qt' layouts of the sample clips against the test's own kinematics;
#            every bad and unsupported conformance file: the C decoder's error class
#   loader   tests/web/loader.mjs: SISRLoader against BVHLoader on unsisrz's output: the same
#            bones and tracks, and the same world position of every bone in every frame
#   page     tests/web/page.sh: web/index.html in headless Chromium (when chromium is there,
#            or can be installed as root): a sample file loaded, a frame stepped to, a
#            screenshot that is not blank and a frame counter that says that frame
# Needs web/sisr.wasm (make web) and three in web/node_modules (installed here with npm from
# web/package-lock.json when missing).  Prints PASS/FAIL/SKIP lines; exit 1 on a failure.
set -u
TOP=$(cd "$(dirname "$0")/../.." && pwd)
cd "$TOP" || exit 1
SISRZ=${SISRZ:-$TOP/sisrz}
T=${SISR_TMP:-$(mktemp -d "${TMPDIR:-/tmp}/sisr-web.XXXXXX")}
[ -n "${SISR_TMP:-}" ] || trap 'rm -rf "$T"' EXIT
failed=0
if ! command -v node > /dev/null 2>&1; then echo "SKIP web: node not installed"; exit 0; fi
[ -f web/sisr.wasm ] || { echo "FAIL web: web/sisr.wasm not built (make web)"; exit 1; }
if [ ! -f web/node_modules/three/package.json ]; then
    (cd web && npm ci --no-audit --no-fund > "$T/npm.log" 2>&1) ||
        { echo "FAIL web: npm ci in web/ failed: $(tail -n 3 "$T/npm.log" | tr '\n' ' ')"; exit 1; }
fi

# ---- the clips and what unsisrz makes of them
corpus=${SISR_CORPUS_DIR:-}
if [ -z "$corpus" ]; then
    for d in "$TOP/../shared/corpus" /work/shared/corpus; do
        if ls "$d"/*.tar.xz > /dev/null 2>&1; then
            corpus=$T/corpus; mkdir -p "$corpus"
            for a in "$d"/*.tar.xz; do tar -xJf "$a" -C "$corpus"; done
            break
        fi
    done
fi
mkdir -p "$T/c"
json_clips= json_loader= n=0
add() { # add LABEL SISR BVH [EXTRA-JSON]
    json_clips="$json_clips${json_clips:+,}{\"label\":\"$1\",\"sisr\":\"$2\",\"bvh\":\"$3\"${4:+,$4}}"
}
code() { # code SISRZ-ARGS... : compress $src with them into $T/c/$n.sisr and decode it
    n=$((n + 1))
    "$SISRZ" -q "$@" -c "$src" > "$T/c/$n.sisr" && "$SISRZ" -q -d -c "$T/c/$n.sisr" > "$T/c/$n.bvh"
}
for src in corpus/bvh/*.bvh; do
    b=$(basename "$src")
    code && add "$b default" "$T/c/$n.sisr" "$T/c/$n.bvh" '"layouts":true' &&
        json_loader="$json_loader${json_loader:+,}{\"label\":\"$b\",\"sisr\":\"$T/c/$n.sisr\",\"bvh\":\"$T/c/$n.bvh\"}"
    "$SISRZ" -q -d -c --frames 37:87 "$T/c/$n.sisr" > "$T/c/$n.range.bvh" &&
        add "$b frames 37..86" "$T/c/$n.sisr" "$T/c/$n.range.bvh" '"first":37,"count":50'
    code --max-fk-error 1cm && add "$b 1cm" "$T/c/$n.sisr" "$T/c/$n.bvh"
    code --lossless && add "$b lossless" "$T/c/$n.sisr" "$T/c/$n.bvh"
done
if [ -n "$corpus" ]; then
    picks=" cmu_daz/02_04.bvh cmu_mb/01_01.bvh cmu_mb_crlf/05_06.bvh cmu_iclone/007_01.bvh bandai1/dataset-1_dash_normal_001.bvh "
    for src in $(cd "$corpus" && find . -name '*.bvh' | sort); do
        rel=${src#./}
        src=$corpus/$rel
        code && add "$rel default" "$T/c/$n.sisr" "$T/c/$n.bvh"
        case "$picks" in *" $rel "*)
            json_loader="$json_loader,{\"label\":\"$rel\",\"sisr\":\"$T/c/$n.sisr\",\"bvh\":\"$T/c/$n.bvh\"}" ;;
        esac
    done
else
    echo "SKIP web: corpus clips: ../shared/corpus not found"
fi
# an archive of the sample clips: each clip by its name, the listing
(cd corpus/bvh && "$SISRZ" -q -o "$T/c/samples.sisr" *.bvh)
names=
for f in corpus/bvh/*.bvh; do
    b=$(basename "$f")
    names="$names${names:+,}\"$b\""
    "$SISRZ" -q -d -c --clip "$b" "$T/c/samples.sisr" > "$T/c/a-$b" &&
        add "archive clip $b" "$T/c/samples.sisr" "$T/c/a-$b" "\"clip\":\"$b\""
done
# the bad and unsupported conformance files, with the class tests/conformance/README.md names
bad=$(sed -n 's/^| \(\(bad\|unsupported\)\/[^ |]*\.sisr\) | \([a-z ]*\) |.*/\1 \3/p' tests/conformance/README.md |
      while read -r f kind; do
          k=$kind; [ "$kind" = "not sisr" ] && k=format
          # inserted without moving the END record's offsets: a reader that starts from the
          # index finds that first (as sisr_archive_open does; python/tests says the same)
          alt=; [ "$f" = unsupported/critical-section.sisr ] && alt=corrupt
          printf '{"label":"%s","sisr":"%s","kind":"%s","alt":"%s"},' "$f" "$TOP/tests/conformance/$f" "$k" "$alt"
      done)
printf '{"clips":[%s],"archives":[{"label":"samples","sisr":"%s","names":[%s]}],"bad":[%s]}\n' \
    "$json_clips" "$T/c/samples.sisr" "$names" "${bad%,}" > "$T/cases.json"
# an archive's clip and a frame range through SISRLoader.setClip / setFrames
"$SISRZ" -q -d -c --clip run.bvh --frames 100:160 "$T/c/samples.sisr" > "$T/c/a-run-100.bvh" &&
    json_loader="$json_loader,{\"label\":\"archive run.bvh frames 100..159\",\"sisr\":\"$T/c/samples.sisr\",\"bvh\":\"$T/c/a-run-100.bvh\",\"clip\":\"run.bvh\",\"first\":100,\"count\":60}"
printf '{"clips":[%s]}\n' "$json_loader" > "$T/loader.json"

node tests/web/decode.mjs "$T/cases.json" || failed=1
node tests/web/loader.mjs "$T/loader.json" || failed=1
real=
[ -n "$corpus" ] && real=$(ls "$corpus"/cmu_mb/*.bvh 2> /dev/null | head -n 1)
CORPUS_CLIP=$real SISRZ=$SISRZ bash tests/web/page.sh "$T" || failed=1
exit $failed
