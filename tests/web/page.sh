#!/usr/bin/env bash
# tests/web/page.sh TMP - web/index.html in headless Chromium (Debian's chromium; installed
# with apt-get when root and missing): one static server (tests/web/serve.py) over a folder
# holding web/ and a sample .sisr file, the page opened with ?file=walk.sisr&frame=42, then
#   - a screenshot (PNG) whose canvas is not blank: many colours, and enough pixels away
#     from the background (tests/web/png_stats.py reads the PNG with the standard library);
#   - the DOM after load: the frame counter says 42, the clip's frame count is there, the page
#     says it is ready and shows no error;
#   - an archive of three sample clips opened with &clip=run.bvh&frame=10: its menu lists the
#     three, the page shows run.bvh at frame 10 of 420;
#   - a real corpus clip (CORPUS_CLIP, when given) opened without a frame plays: after 30
#     animation frames in real time its counter has moved past 0, with the clip's frame count
#     and no error (the page reports them to tests/web/serve.py).
set -u
T=$1
TOP=$(cd "$(dirname "$0")/../.." && pwd)
SISRZ=${SISRZ:-$TOP/sisrz}
CHROME=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$CHROME" ] && [ "$(id -u)" = 0 ] && command -v apt-get > /dev/null 2>&1; then
    echo "web page: apt-get install chromium" >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium > "$T/apt-chromium.log" 2>&1 ||
        { apt-get update >> "$T/apt-chromium.log" 2>&1 &&
          DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium >> "$T/apt-chromium.log" 2>&1; }
    CHROME=$(command -v chromium || true)
fi
if [ -z "$CHROME" ]; then echo "SKIP web page: no chromium (apt-get install chromium)"; exit 0; fi
S=$T/site
rm -rf "$S" && mkdir -p "$S" && ln -s "$TOP/web" "$S/web"
"$SISRZ" -q -c "$TOP/corpus/bvh/walk.bvh" > "$S/walk.sisr" || { echo "FAIL web page: sisrz"; exit 1; }
# one server for the whole test: it serves the site until the page's playing report (below)
rm -f "$T/played.json" "$T/played.json.port"
python3 "$TOP/tests/web/serve.py" "$S" "$T/played.json" &
server=$!
trap 'kill $server 2> /dev/null' EXIT
for _ in $(seq 50); do [ -s "$T/played.json.port" ] && break; sleep 0.1; done
port=$(cat "$T/played.json.port")
url="http://127.0.0.1:$port/web/index.html?file=../walk.sisr&frame=42"
flags="--headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader --window-size=960,600 --virtual-time-budget=15000 --user-data-dir=$T/chrome"
failed=0
# shellcheck disable=SC2086
timeout 120 "$CHROME" $flags --screenshot="$T/shot.png" "$url" > "$T/chrome1.log" 2>&1
# shellcheck disable=SC2086
timeout 120 "$CHROME" $flags --dump-dom "$url" > "$T/dom.html" 2> "$T/chrome2.log"
if [ -s "$T/shot.png" ] && stats=$(python3 "$TOP/tests/web/png_stats.py" "$T/shot.png" 0 0 960 500) &&
   python3 -c "import sys; c, f = map(float, sys.argv[1:3]); sys.exit(0 if c >= 16 and f >= 0.002 else 1)" $stats; then
    echo "PASS web page: the canvas shows the skeleton ($stats: colours, share of pixels off the background)"
else
    failed=1; echo "FAIL web page: screenshot blank or missing (${stats:-no stats}); $(tail -n 3 "$T/chrome1.log" | tr '\n' ' ')"
fi
if grep -q 'id="frame" class="num">42<' "$T/dom.html" && grep -q 'id="frames" class="num">480<' "$T/dom.html" &&
   grep -q 'data-ready="1"' "$T/dom.html" && grep -q '<span id="error"></span>' "$T/dom.html"; then
    echo "PASS web page: stepped to frame 42 of 480, no error"
else
    failed=1; echo "FAIL web page: the DOM: $(grep -o 'id="\(frame\|frames\|error\)"[^<]*<' "$T/dom.html" | tr '\n' ' ')"
fi
# an archive, its clip picked by name (the Clip menu shows every clip), and a frame of it
(cd "$TOP/corpus/bvh" && "$SISRZ" -q -o "$S/clips.sisr" walk.bvh run.bvh jump.bvh)
# shellcheck disable=SC2086
timeout 120 "$CHROME" $flags --dump-dom "http://127.0.0.1:$port/web/index.html?file=../clips.sisr&clip=run.bvh&frame=10" \
    > "$T/dom3.html" 2> "$T/chrome4.log"
if grep -q 'id="frame" class="num">10<' "$T/dom3.html" && grep -q 'id="frames" class="num">420<' "$T/dom3.html" &&
   [ "$(grep -o '<option value="[0-9]"' "$T/dom3.html" | wc -l)" = 3 ] && grep -q 'run.bvh: 420 frames' "$T/dom3.html" &&
   grep -q '<span id="error"></span>' "$T/dom3.html"; then
    echo "PASS web page: an archive's clip by name (3 in its menu): run.bvh, frame 10 of 420"
else
    failed=1; echo "FAIL web page: archive clip: $(grep -o 'id="\(frame\|frames\|error\|about\)"[^<]*<' "$T/dom3.html" | tr '\n' ' ')"
fi

# a real corpus clip (tests/web/run.sh passes CORPUS_CLIP), opened without a frame: it plays.
# In real time (playback needs it), the page reports its frame counter after 30 animation
# frames to the server (tests/web/serve.py), whose POST ends it.
if [ -n "${CORPUS_CLIP:-}" ] && "$SISRZ" -q -c "$CORPUS_CLIP" > "$S/real.sisr"; then
    n=$("$SISRZ" -q -l "$S/real.sisr" | awk 'NR == 2 { print $1 }')
    "$CHROME" --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
        --window-size=960,600 --user-data-dir="$T/chrome2" \
        "http://127.0.0.1:$port/web/index.html?file=../real.sisr&report=/played" > "$T/chrome3.log" 2>&1 &
    chrome=$!
    for _ in $(seq 1200); do [ -s "$T/played.json" ] && break; kill -0 "$server" 2> /dev/null || break; sleep 0.1; done
    kill "$chrome" 2> /dev/null
    wait "$chrome" 2> /dev/null
    r=$(cat "$T/played.json" 2> /dev/null)
    if python3 -c "import json, sys; r = json.loads(sys.argv[1]); sys.exit(0 if r['frame'] > 0 and r['frames'] == int(sys.argv[2]) and not r['error'] else 1)" "$r" "$n" 2> /dev/null; then
        echo "PASS web page: $(basename "$(dirname "$CORPUS_CLIP")")/$(basename "$CORPUS_CLIP") plays (after 30 animation frames: $r)"
    else
        failed=1; echo "FAIL web page: $CORPUS_CLIP does not play: ${r:-no report in 120 s}; $(tail -n 2 "$T/chrome3.log" | tr '\n' ' ')"
    fi
fi
exit $failed
