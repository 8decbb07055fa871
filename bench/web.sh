#!/usr/bin/env bash
# bench/web.sh [CLIP.bvh...] - the web decoder in headless Chromium (web/bench.html): for each
# clip (default: the largest clip of each corpus dataset, from ../shared/corpus unpacked into
# a temporary folder), sisrz at the default bound and unsisrz's text of it, then in the browser
# sisr.decode, SISRLoader.parse and three.js's BVHLoader.parse of the text, the median of 7
# rounds each.  Prints a Markdown table with the bytes (the .sisr file, the BVH text, and the
# text gzip'd -9 as a server would send it) and the times.  Needs make web, web/node_modules
# (npm ci in web/) and chromium.
set -eu
TOP=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d "${TMPDIR:-/tmp}/sisr-webbench.XXXXXX")
server=
trap '[ -n "$server" ] && kill "$server" 2> /dev/null; rm -rf "$T"' EXIT
clips=("$@")
if [ ${#clips[@]} = 0 ]; then
    mkdir -p "$T/corpus"
    for a in "$TOP"/../shared/corpus/*.tar.xz; do tar -xJf "$a" -C "$T/corpus"; done
    for d in "$T"/corpus/*/; do clips+=("$(ls -S "$d"*.bvh | head -n 1)"); done
fi
mkdir -p "$T/site" && ln -s "$TOP/web" "$T/site/web"
names=
for c in "${clips[@]}"; do
    n=$(basename "$(dirname "$c")")_$(basename "$c" .bvh)
    "$TOP/sisrz" -q -c "$c" > "$T/site/$n.sisr"
    "$TOP/sisrz" -q -d -c "$T/site/$n.sisr" > "$T/site/$n.bvh"
    names="$names${names:+,}$n"
done
python3 "$TOP/tests/web/serve.py" "$T/site" "$T/out.json" &
server=$!
for _ in $(seq 50); do [ -s "$T/out.json.port" ] && break; sleep 0.1; done
chromium --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --user-data-dir="$T/chrome" "http://127.0.0.1:$(cat "$T/out.json.port")/web/bench.html?clips=$names&rounds=7" \
    > /dev/null 2>&1 &
chrome=$!
wait "$server" || true
server=
kill "$chrome" 2> /dev/null || true
python3 - "$T/out.json" "$T/site" <<'PY'
import gzip, json, os, sys
r = json.load(open(sys.argv[1]))
print(f"{r['userAgent'].split(')')[-1].strip()}; wasm instantiated in {r['initMs']:.0f} ms; median of {r['rounds']} rounds\n")
print("| clip | frames | .sisr bytes | BVH text | BVH gzip -9 | sisr.decode ms | SISRLoader.parse ms | BVHLoader.parse ms | BVHLoader / SISRLoader |")
print("|---|---|---|---|---|---|---|---|---|")
for c in r["clips"]:
    gz = len(gzip.compress(open(os.path.join(sys.argv[2], c["name"] + ".bvh"), "rb").read(), 9))
    print(f"| {c['name']} | {c['frames']} | {c['sisrBytes']} | {c['bvhBytes']} | {gz} | {c['decodeMs']:.2f} | "
          f"{c['sisrLoaderMs']:.2f} | {c['bvhLoaderMs']:.2f} | {c['bvhLoaderMs'] / c['sisrLoaderMs']:.1f} |")
PY
