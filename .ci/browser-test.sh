#!/usr/bin/env bash
# Plays an animation page written by forcenav_report::animate_run (or the 3-D viewer of
# animate_run3) in headless Chromium and checks it: the page comes up (data-ready,
# data-frames > 0), plays (#autoplay moves the time shown), logs no errors (its own
# <pre id="errors"> capture, and Chromium's console log), its title is the run's scenario
# name, and a screenshot is not blank (it shows the mode colours, and the obstacle grey when
# the world has obstacles: for the 3-D viewer its shaded faces). On a 3-D page
# (<body data-dim="3">) the API probe also drags the canvas, turns the wheel and pinches
# with two touch pointers: each must move the camera (forcenavAnimate.view()) and change
# the canvas's pixels.
#
# usage: .ci/browser-test.sh RUN_DIR HTML
#
# Installs nothing. Uses the first of chromium, chromium-browser, google-chrome,
# google-chrome-stable on PATH; without one it prints "browser test skipped: no chromium"
# and exits 0, or 1 when FORCENAV_REQUIRE_BROWSER is set (to anything). Needs python3 (no
# extra packages) for the checks.
#
# Writes screenshot.png, dom.html and the browser logs into $FORCENAV_BROWSER_OUT, by
# default <HTML without .html>.browser-test/ next to the page.
#
# Exit status: 0 passed (or skipped), 1 a check failed, 2 usage.
set -euo pipefail

if [ $# -ne 2 ]; then
    echo "usage: $0 RUN_DIR HTML" >&2
    exit 2
fi
run_dir=$1
html=$2
fail() {
    echo "browser test FAILED: $*" >&2
    exit 1
}
[ -d "$run_dir" ] || { echo "$0: run directory $run_dir does not exist" >&2; exit 2; }
[ -f "$run_dir/summary.json" ] || { echo "$0: $run_dir has no summary.json" >&2; exit 2; }
[ -f "$html" ] || { echo "$0: page $html does not exist" >&2; exit 2; }

browser=""
for c in chromium chromium-browser google-chrome google-chrome-stable; do
    if command -v "$c" >/dev/null 2>&1; then
        browser=$(command -v "$c")
        break
    fi
done
if [ -z "$browser" ]; then
    echo "browser test skipped: no chromium"
    if [ -n "${FORCENAV_REQUIRE_BROWSER+set}" ]; then
        echo "FORCENAV_REQUIRE_BROWSER is set: a browser is required" >&2
        exit 1
    fi
    exit 0
fi
command -v python3 >/dev/null 2>&1 || fail "python3 is needed for the checks"

started=$(date +%s.%N)
out=${FORCENAV_BROWSER_OUT:-${html%.html}.browser-test}
mkdir -p "$out"
out=$(cd "$out" && pwd)
url=$(python3 -c 'import pathlib, sys; print(pathlib.Path(sys.argv[1]).resolve().as_uri())' "$html")
profiles=()
cleanup() {
    local p
    for p in "${profiles[@]+"${profiles[@]}"}"; do rm -rf "$p"; done
}
trap cleanup EXIT

# One headless Chromium run with a fresh profile; stdout to $1, stderr to $2, then flags.
chrome() {
    local stdout=$1 stderr=$2 profile status
    shift 2
    profile=$(mktemp -d)
    profiles+=("$profile")
    status=0
    timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-quic \
        --no-first-run --disable-background-networking --disable-component-update \
        --disable-sync --disable-extensions --disable-dev-shm-usage --hide-scrollbars \
        --mute-audio --no-default-browser-check --user-data-dir="$profile" \
        "$@" >"$stdout" 2>"$stderr" || status=$?
    return $status
}

echo "browser test: $("$browser" --version 2>/dev/null || echo "$browser") on $url"

# (1) A screenshot after 3 s (virtual time) of playing at 50x.
rm -f "$out/screenshot.png"
chrome "$out/screenshot.stdout.log" "$out/screenshot.stderr.log" \
    --screenshot="$out/screenshot.png" --window-size=1000,800 --virtual-time-budget=3000 \
    "$url#autoplay" ||
    fail "chromium --screenshot exited with status $? (see $out/screenshot.stderr.log)"
[ -s "$out/screenshot.png" ] || fail "chromium wrote no screenshot (see $out/screenshot.stderr.log)"

# (2) The DOM after up to 6 s of virtual time, and the console log.
chrome "$out/dom.html" "$out/dom.stderr.log" \
    --enable-logging=stderr --v=0 --window-size=1000,800 --virtual-time-budget=6000 \
    --dump-dom "$url#autoplay" ||
    fail "chromium --dump-dom exited with status $? (see $out/dom.stderr.log)"

# (3) The test API: a copy of the page with a script that seeks, plays and pauses through
# window.forcenavAnimate and writes what it saw into <body data-api>.
python3 - "$html" "$out/api.html" <<'PY'
import sys
page = open(sys.argv[1], encoding="utf-8").read()
probe = """<script>
(function () {
  var out = {};
  function done() { document.body.setAttribute("data-api", JSON.stringify(out)); }
  try {
    var A = window.forcenavAnimate;
    out.ready = !!A && A.ready === true;
    out.frames = A.frames;
    out.t0 = A.t0; out.t1 = A.t1;
    A.pause();
    out.mid = A.seek((A.t0 + A.t1) / 2);
    out.low = A.seek(A.t0 - 100);
    out.high = A.seek(A.t1 + 100);
    out.readout = document.getElementById("readout").textContent;
    A.seek(A.t0);
    if (A.dim === 3) {
      // The 3-D viewer: a drag orbits, the wheel and a two-finger pinch zoom; each must move
      // the camera (view()) and change the canvas's pixels.
      var cv = document.getElementById("view");
      var rect = cv.getBoundingClientRect();
      var cx = rect.left + rect.width / 2, cy = rect.top + rect.height / 2;
      var pe = function (type, x, y, id, kind, buttons) {
        cv.dispatchEvent(new PointerEvent(type, {
          clientX: x, clientY: y, pointerId: id, pointerType: kind, isPrimary: id === 1 || id === 11,
          button: 0, buttons: buttons, bubbles: true, cancelable: true }));
      };
      var v0 = A.view(), img0 = cv.toDataURL();
      pe("pointerdown", cx, cy, 1, "mouse", 1);
      pe("pointermove", cx + 120, cy + 40, 1, "mouse", 1);
      pe("pointerup", cx + 120, cy + 40, 1, "mouse", 0);
      var v1 = A.view(), img1 = cv.toDataURL();
      out.orbit = { az0: v0.azimuth, az1: v1.azimuth, el0: v0.elevation, el1: v1.elevation,
                    pixels: img1 !== img0, attr: document.body.getAttribute("data-view") };
      cv.dispatchEvent(new WheelEvent("wheel", {
        deltaY: -400, clientX: cx, clientY: cy, bubbles: true, cancelable: true }));
      var v2 = A.view(), img2 = cv.toDataURL();
      out.zoom = { d0: v1.distance, d1: v2.distance, pixels: img2 !== img1 };
      pe("pointerdown", cx - 40, cy, 11, "touch", 1);
      pe("pointerdown", cx + 40, cy, 12, "touch", 1);
      pe("pointermove", cx - 90, cy, 11, "touch", 1);
      pe("pointermove", cx + 90, cy, 12, "touch", 1);
      pe("pointerup", cx - 90, cy, 11, "touch", 0);
      pe("pointerup", cx + 90, cy, 12, "touch", 0);
      var v3 = A.view(), img3 = cv.toDataURL();
      out.pinch = { d0: v2.distance, d1: v3.distance, turned: v3.azimuth - v2.azimuth,
                    pixels: img3 !== img2 };
      A.setView(v0.azimuth, v0.elevation, v0.distance);
    }
    A.play();
    out.playing = A.playing();
    // Poll for the clock to move: under --virtual-time-budget on a loaded machine the first
    // animation frames can come late (a fixed 500 ms wait once saw time() still at t0).
    var tries = 0;
    (function poll() {
      try {
        out.later = A.time();
        if (out.later > A.t0 || ++tries >= 40) {
          A.pause(); out.paused = !A.playing(); done();
        } else { setTimeout(poll, 100); }
      } catch (e) { out.error = String(e); done(); }
    })();
  } catch (e) { out.error = String(e); done(); }
})();
</script>
</body>"""
k = page.rindex("</body>")
open(sys.argv[2], "w", encoding="utf-8").write(page[:k] + probe + page[k + len("</body>"):])
PY
api_url=$(python3 -c 'import pathlib, sys; print(pathlib.Path(sys.argv[1]).resolve().as_uri())' "$out/api.html")
chrome "$out/api-dom.html" "$out/api.stderr.log" \
    --window-size=1000,800 --virtual-time-budget=6000 --dump-dom "$api_url" ||
    fail "chromium --dump-dom of the API probe exited with status $? (see $out/api.stderr.log)"

python3 - "$run_dir" "$out" <<'PY' || exit 1
import html, json, re, struct, sys, zlib
from collections import Counter
from pathlib import Path

run_dir, out = Path(sys.argv[1]), Path(sys.argv[2])
problems = []

# --- the DOM ---------------------------------------------------------------------------
dom = (out / "dom.html").read_text(encoding="utf-8", errors="replace")
if "<body" not in dom:
    problems.append("--dump-dom gave no document (see dom.stderr.log)")
m = re.search(r'<pre id="errors"[^>]*>(.*?)</pre>', dom, re.S)
if m is None:
    problems.append('no <pre id="errors"> in the DOM: is this an animate_run page?')
elif m.group(1).strip():
    problems.append("the page reported errors:\n    " + html.unescape(m.group(1)).strip().replace("\n", "\n    "))
m = re.search(r'<html[^>]*\bdata-errors="(\d+)"', dom)
if m and int(m.group(1)) != 0:
    problems.append(f"the page counted {m.group(1)} error(s)")
body = re.search(r"<body([^>]*)>", dom)
attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', body.group(1))) if body else {}
dim3 = attrs.get("data-dim") == "3"
if dim3 and not re.fullmatch(r"-?[\d.]+ -?[\d.]+ [\d.e+-]+", attrs.get("data-view", "")):
    problems.append(f"the 3-D page shows no view (data-view={attrs.get('data-view')!r})")
if attrs.get("data-ready") != "true":
    problems.append(f"the page never became ready (data-ready={attrs.get('data-ready')!r})")
try:
    frames = int(attrs.get("data-frames", "0"))
except ValueError:
    frames = 0
if frames <= 0:
    problems.append(f"data-frames is {attrs.get('data-frames')!r}, expected a positive count")
with open(run_dir / "trajectory.csv", encoding="utf-8") as f:
    first = None
    rows = 0
    for line in f:
        rows += 1
        if rows == 2:
            first = line
rows -= 1
if frames > rows:
    problems.append(f"{frames} frames but trajectory.csv has only {rows} rows")
if frames > 20000:
    problems.append(f"{frames} frames (more than 20000)")
t_shown = float(attrs.get("data-t", "nan"))
t_first = float(first.split(",")[0]) if first else float("nan")
if not t_shown > t_first:
    problems.append(f"#autoplay did not play: time shown {t_shown} (first row at t = {t_first})")
summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
options = summary.get("options", {})
name = options.get("name", "")
m = re.search(r"<title>(.*?)</title>", dom, re.S)
title = html.unescape(m.group(1)).strip() if m else None
if title != name:
    problems.append(f"title {title!r}, expected the scenario name {name!r}")
for control in ('id="play"', 'id="slider"', 'id="speed"', 'id="readout"', "<canvas"):
    if control not in dom:
        problems.append(f"{control} missing from the DOM")

# --- the test API (window.forcenavAnimate) --------------------------------------------
api_dom = (out / "api-dom.html").read_text(encoding="utf-8", errors="replace")
m = re.search(r'<body[^>]*\bdata-api="([^"]*)"', api_dom)
if m is None:
    problems.append("the API probe wrote nothing (window.forcenavAnimate missing or broken?)")
else:
    api = json.loads(html.unescape(m.group(1)))
    t0, t1 = api.get("t0"), api.get("t1")
    ok = (api.get("error") is None and api.get("ready") is True and api.get("frames") == frames
          and isinstance(t0, (int, float)) and isinstance(t1, (int, float)) and t1 > t0
          and abs(api.get("mid", 1e300) - (t0 + t1) / 2) < 1e-9 * max(1.0, abs(t1))
          and api.get("low") == t0 and api.get("high") == t1
          and api.get("playing") is True and api.get("paused") is True
          and isinstance(api.get("later"), (int, float)) and api["later"] > t0
          and all(s in api.get("readout", "") for s in ("t =", "mode:", "\u2016f\u2016", "\u03c6")))
    if not ok:
        problems.append(f"window.forcenavAnimate misbehaves: {api}")
    if dim3:
        orbit, zoom, pinch = api.get("orbit") or {}, api.get("zoom") or {}, api.get("pinch") or {}
        num = lambda v: isinstance(v, (int, float))
        if not (orbit.get("pixels") is True and num(orbit.get("az0")) and num(orbit.get("az1"))
                and abs(orbit["az1"] - orbit["az0"]) > 1 and orbit.get("el1") != orbit.get("el0")
                and re.fullmatch(r"\S+ \S+ \S+", orbit.get("attr") or "")):
            problems.append(f"dragging does not orbit the 3-D view: {orbit}")
        if not (zoom.get("pixels") is True and num(zoom.get("d0")) and num(zoom.get("d1"))
                and zoom["d1"] < zoom["d0"]):
            problems.append(f"the wheel does not zoom the 3-D view: {zoom}")
        if not (pinch.get("pixels") is True and num(pinch.get("d0")) and num(pinch.get("d1"))
                and pinch["d1"] < pinch["d0"] and pinch.get("turned") == 0):
            problems.append(f"a pinch does not zoom the 3-D view: {pinch}")
m = re.search(r'<pre id="errors"[^>]*>(.*?)</pre>', api_dom, re.S)
if m and m.group(1).strip():
    problems.append("the page reported errors under the API probe:\n    " + html.unescape(m.group(1)).strip())

# --- the console log -------------------------------------------------------------------
console = [l for l in (out / "dom.stderr.log").read_text(errors="replace").splitlines()
           if ":CONSOLE" in l]
bad = [l for l in console if "forcenav-animate ready" not in l]
if bad:
    problems.append("console messages besides the ready line:\n    " + "\n    ".join(bad[:20]))

# --- the screenshot --------------------------------------------------------------------
def read_png(path):
    data = path.read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, ihdr = 8, [], None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", chunk)
        elif kind == b"IDAT":
            idat.append(chunk)
        elif kind == b"IEND":
            break
    w, h, depth, ctype, _, _, interlace = ihdr
    channels = {0: 1, 2: 3, 4: 2, 6: 4}.get(ctype)
    if depth != 8 or channels is None or interlace:
        raise ValueError(f"unsupported PNG (depth {depth}, colour type {ctype}, interlace {interlace})")
    raw = zlib.decompress(b"".join(idat))
    bpp, stride = channels, w * channels
    img, prev, p = bytearray(), bytearray(stride), 0
    for _ in range(h):
        ftype, line = raw[p], bytearray(raw[p + 1:p + 1 + stride])
        p += 1 + stride
        if ftype == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif ftype == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif ftype == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif ftype == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else (b if pb <= pc else c))) & 255
        elif ftype != 0:
            raise ValueError(f"bad filter type {ftype}")
        img += line
        prev = line
    return w, h, channels, bytes(img)

try:
    w, h, ch, img = read_png(out / "screenshot.png")
except Exception as e:  # noqa: BLE001
    problems.append(f"screenshot.png: {e}")
else:
    if (w, h) != (1000, 800):
        problems.append(f"screenshot is {w}x{h}, expected 1000x800")
    # Pixel counts per colour (alpha ignored), then the statistics over the colours.
    if ch >= 3:
        hist = Counter(img[i:i + 3] for i in range(0, len(img), ch))
    else:
        hist = Counter(bytes((img[i],) * 3) for i in range(0, len(img), ch))
    near = lambda px, ref, tol=12: all(abs(a - b) <= tol for a, b in zip(px, ref))
    colours = hist
    ink = w * h - hist.get(b"\xff\xff\xff", 0)
    blue = sum(n for px, n in hist.items() if near(px, (31, 119, 180)))
    red = sum(n for px, n in hist.items() if near(px, (214, 39, 40)))
    grey = sum(n for px, n in hist.items() if near(px, (170, 170, 170), 3))
    # The 3-D viewer's faces: shaded greys with blue 10 above red and green.
    faces = sum(n for px, n in hist.items()
                if 8 <= px[2] - px[0] <= 12 and abs(px[0] - px[1]) <= 2 and 100 <= px[0] <= 230)
    frac = ink / (w * h)
    print(f"screenshot: {w}x{h}, {100 * frac:.1f} % non-white, {len(colours)} colours, "
          f"{blue} free-blue, {red} contact-red, {grey} obstacle-grey pixels")
    if not 0.02 < frac < 0.98:
        problems.append(f"screenshot looks blank: {100 * frac:.2f} % non-white pixels")
    if len(colours) < 20:
        problems.append(f"screenshot has only {len(colours)} distinct colours")
    if blue + red < 50:
        problems.append(f"screenshot shows no path or robot ({blue} blue, {red} red pixels)")
    if dim3:
        print(f"screenshot: {faces} shaded obstacle-face pixels")
        if options.get("world", {}).get("obstacles") and faces < 1000:
            problems.append(f"screenshot shows no obstacle faces ({faces} pixels)")
    elif options.get("world", {}).get("obstacles") and grey < 50:
        problems.append(f"screenshot shows no obstacles ({grey} grey pixels)")

if problems:
    print("browser test FAILED:\n  - " + "\n  - ".join(problems), file=sys.stderr)
    print(f"  (files in {out})", file=sys.stderr)
    sys.exit(1)
print(f"page: ready, {frames} frames of {rows} rows, time shown {t_shown:g} s after #autoplay, no errors, "
      f"{len(console)} console line(s); API: seek/play/pause ok"
      + ("; 3-D view: orbit, wheel zoom and pinch zoom ok" if dim3 else ""))
PY

ended=$(date +%s.%N)
printf 'browser test passed in %.1f s (screenshot %s)\n' \
    "$(python3 -c "print($ended - $started)")" "$out/screenshot.png"
