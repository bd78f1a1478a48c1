#!/usr/bin/env python3
"""Opens the view.html of arm_plan runs in headless Chromium (software WebGL, no network) and
checks that each renders (by default the default scenario, the UR5e cell and case 3): the page
reports it rendered and logged no script error, the 3-D canvas shows the arm's and the
obstacles' colours, the file stays under 5 MB, and the page loads nothing (no request it
initiates, no http(s) reference in a src, href or url()).

usage: check_viewer.py --cli ARM_PLAN --scenarios DIR --work DIR [--name SCENARIO ...]
                       [--screenshot-to FILE --screenshot-of SCENARIO --at SECONDS]
                                                             (the README's screenshot)
                       [--markdown FILE]                     (docs/benchmarks.md's table)
Prints one line per scenario: size, time to the first frame, pixel counts. Exit 1 on failure.
"""
import argparse
import html.parser
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

MAX_BYTES = 5 * 1024 * 1024
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
    "--window-size=1280,800", "--hide-scrollbars",
    # No network: names resolve nowhere, and the browser's own services stay off.
    "--host-resolver-rules=MAP * ~NOTFOUND", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run", "--no-default-browser-check",
    "--enable-logging=stderr", "--v=0",
]


class StatusParser(html.parser.HTMLParser):
    """The attributes of <div id="status"> in the DOM Chromium dumps."""

    def __init__(self):
        super().__init__()
        self.status = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id") == "status":
            self.status = a


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("check_viewer: no chromium on PATH (Debian package chromium, scripts/deps.sh)")


def static_references(text):
    """http(s) or protocol-relative references a page would load: src/href/url()/@import."""
    pattern = re.compile(r"""(?:\b(?:src|href|srcset|poster|data|action)\s*=\s*["']?\s*|"""
                         r"""url\(\s*["']?|@import\s+["']?)(?:https?:)?//""", re.I)
    return [text[max(0, m.start() - 30):m.end() + 30] for m in pattern.finditer(text)]


def page_requests(net_log, page_url):
    """URLs requested on the page's behalf (the browser's own background requests excluded)."""
    with open(net_log, encoding="utf-8") as f:
        log = json.load(f)
    names = {v: k for k, v in log["constants"]["logEventTypes"].items()}
    urls = []
    for e in log["events"]:
        p = e.get("params") or {}
        if names.get(e["type"]) == "URL_REQUEST_START_JOB" and "url" in p:
            if p.get("initiator") != "not an origin" and p["url"].split("#")[0] != page_url:
                urls.append(p["url"])
    return urls


def read_png(path):
    """Width, height, bytes per pixel and unfiltered rows of an 8-bit RGB(A) PNG."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat = 8, []
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + length
    assert depth == 8 and ctype in (2, 6) and interlace == 0, (depth, ctype, interlace)
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = width * bpp
    prev = bytearray(stride)
    rows = []
    for y in range(height):
        ft = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if ft == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif ft == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif ft == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif ft == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


def colour_counts(png, rect):
    """Pixels of the arm's orange and of the obstacles' blue-grey inside the 3-D canvas."""
    width, height, bpp, rows = read_png(png)
    left, top, w, h = rect
    arm = obstacle = 0
    colours = set()
    for y in range(max(0, top), min(height, top + h)):
        row = rows[y]
        for x in range(max(0, left), min(width, left + w)):
            r, g, b = row[x * bpp], row[x * bpp + 1], row[x * bpp + 2]
            colours.add((r >> 3, g >> 3, b >> 3))
            if r > 150 and r - g > 50 and g > 40 and b < 90:
                arm += 1
            elif b > r + 18 and b >= g and 60 < b < 235 and g - r > 5:
                obstacle += 1
    return arm, obstacle, len(colours)


def check(args, name, browser):
    out = os.path.join(args.work, name)
    if os.path.exists(out):
        shutil.rmtree(out)
    scenario = os.path.join(args.scenarios, name + ".yaml")
    subprocess.run([args.cli, "run", scenario, "--out", out, "--quiet"], check=True)
    page = os.path.join(out, "view.html")
    errors = []
    size = os.path.getsize(page)
    if size > MAX_BYTES:
        errors.append(f"view.html is {size} bytes, above {MAX_BYTES}")
    with open(page, encoding="utf-8") as f:
        text = f.read()
    refs = static_references(text)
    if refs:
        errors.append("references to load: " + "; ".join(refs[:3]))

    url = "file://" + os.path.abspath(page)
    shot = os.path.join(out, "screenshot.png")
    with tempfile.TemporaryDirectory() as profile:
        net_log = os.path.join(profile, "net.json")
        run = run_browser(
            [browser, *CHROMIUM_FLAGS, f"--user-data-dir={profile}/user",
             "--virtual-time-budget=4000", f"--log-net-log={net_log}", f"--screenshot={shot}",
             "--dump-dom", url], text=True)
        requests = page_requests(net_log, url)
    if requests:
        errors.append("the page requested " + ", ".join(requests[:3]))
    console = [ln for ln in run.stderr.splitlines()
               if "CONSOLE" in ln and "GL Driver Message" not in ln]
    script_errors = [ln for ln in console if re.search(r"Uncaught|Error|error", ln)]
    if script_errors:
        errors.append("script errors: " + " | ".join(script_errors[:3]))
    parser = StatusParser()
    parser.feed(run.stdout)
    st = parser.status or {}
    if st.get("data-state") != "rendered":
        errors.append(f"the page did not report rendered: {st or 'no #status in the DOM'}"
                      f" {st.get('data-message', '')}")
    arm = obstacle = distinct = 0
    if not errors:
        rect = [int(v) for v in st["data-canvas"].split(",")]
        arm, obstacle, distinct = colour_counts(shot, rect)
        if arm < 300:
            errors.append(f"only {arm} pixels of the arm's colour in the canvas")
        if obstacle < 300:
            errors.append(f"only {obstacle} pixels of the obstacles' colour in the canvas")
        if distinct < 50:
            errors.append(f"the canvas is nearly blank ({distinct} distinct colours)")
    args.rows.append((name, size, st.get("data-ms", "?"), not errors))
    print(f"{name}: view.html {size / 1e6:.2f} MB, first frame at {st.get('data-ms', '?')} ms, "
          f"arm {arm} px, obstacles {obstacle} px, {distinct} colours"
          + ("" if not errors else "\n  FAILED: " + "\n  FAILED: ".join(errors)))
    if not errors and args.screenshot_to and name == args.screenshot_of:
        with tempfile.TemporaryDirectory() as profile:
            run_browser([browser, *CHROMIUM_FLAGS, f"--user-data-dir={profile}/user",
                         "--virtual-time-budget=4000", f"--screenshot={args.screenshot_to}",
                         f"{url}#t={args.at}"], check=True)
    return not errors


def run_browser(cmd, **kw):
    """Headless Chromium, given 240 s; a run that hangs (a busy machine) is tried once more."""
    for attempt in (1, 2):
        try:
            return subprocess.run(cmd, capture_output=True, timeout=240, **kw)
        except subprocess.TimeoutExpired:
            if attempt == 2:
                raise
            print(f"  the browser took over 240 s on {cmd[-1]}; once more", file=sys.stderr)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--scenarios", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--name", action="append")
    ap.add_argument("--screenshot-to")
    ap.add_argument("--screenshot-of", default="ur5e_cell")
    ap.add_argument("--at", type=float, default=0.0)
    ap.add_argument("--markdown")
    args = ap.parse_args()
    args.rows = []
    # Capsule links, URDF cylinders with a mesh and a replan, prisms and a capsule obstacle.
    args.name = args.name or ["default", "ur5e_cell", "case3_pick_and_place"]
    os.makedirs(args.work, exist_ok=True)
    browser = chromium()
    ok = [check(args, name, browser) for name in args.name]
    if args.markdown:
        version = subprocess.run([browser, "--version"], capture_output=True, text=True).stdout
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write("## The run viewer\n\n`tests/viewer/check_viewer.py`: each scenario's "
                    f"`view.html` opened in headless {version.strip()} (software WebGL, "
                    "1280 × 800, no network). *First frame* is `performance.now()` when the "
                    "page first rendered its scene, from the start of navigation.\n\n"
                    "| scenario | view.html | first frame | checks |\n|---|---|---|---|\n")
            for name, size, ms, passed in args.rows:
                f.write(f"| `{name}` | {size / 1e6:.2f} MB | {ms} ms | "
                        f"{'passed' if passed else 'FAILED'} |\n")
    sys.exit(0 if all(ok) else 1)


if __name__ == "__main__":
    main()
