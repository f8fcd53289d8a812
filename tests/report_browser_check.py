"""The cohort report in a real headless browser (Debian's Chromium):

    python3 tests/report_browser_check.py OUTPUT_DIR SCREENSHOT.png NAME [NAME ...]

loads OUTPUT_DIR/report.html from disk, lets its scripts run, and checks that every
subject-hemisphere NAME has its row, that every image loaded (none broken: the thumbnails, and
the group maps' figure when the group level wrote one), and how long the page took to load (the page's own performance clock, at its load event); then takes a
screenshot. Exits non-zero, saying why, on any failure.
"""

import re
import subprocess
import sys
import tempfile
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
# As root, without a sandbox; no network, no background services (the machine's network is
# closed: their connections would only be refused).
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars"]
MAX_LOAD_MS = 2000


def chromium(profile, *args):
    command = [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    out, screenshot, names = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve(), sys.argv[3:]
    url = (out / "report.html").as_uri()
    with tempfile.TemporaryDirectory() as profile:
        dom = chromium(profile, "--virtual-time-budget=10000", "--dump-dom", url)
        if dom.returncode != 0 or "<body" not in dom.stdout:
            sys.exit(f"report check: chromium could not load {url}: {dom.stderr[-2000:]}")
        body = re.search(r"<body([^>]*)>", dom.stdout).group(1)
        attributes = dict(re.findall(r'data-([a-z-]+)="([^"]*)"', body))
        missing = [n for n in names if f'<tr id="{n}">' not in dom.stdout]
        if missing:
            sys.exit(f"report check: no row for {', '.join(missing)}")
        if "images-loaded" not in attributes:
            sys.exit("report check: the page's load event did not run")
        loaded, broken = int(attributes["images-loaded"]), int(attributes["images-broken"])
        images = dom.stdout.count("<img")
        if broken or loaded != images:
            sys.exit(f"report check: {loaded} images loaded, {broken} broken, of {images}")
        thumbnails = dom.stdout.count('class="thumb"')
        if thumbnails == 0:
            sys.exit("report check: no thumbnail")
        if (out / "group").is_dir() and 'alt="group maps"' not in dom.stdout:
            sys.exit("report check: the group maps were written but the page does not show them")
        load_ms = int(attributes["load-ms"])
        if load_ms > MAX_LOAD_MS:
            sys.exit(f"report check: the page took {load_ms} ms to load (more than {MAX_LOAD_MS})")
        shot = chromium(profile, "--window-size=1500,1100", f"--screenshot={screenshot}", url)
        if shot.returncode != 0 or not screenshot.exists():
            sys.exit(f"report check: no screenshot: {shot.stderr[-2000:]}")
    print(f"report check: {len(names)} rows, {loaded} images loaded in {load_ms} ms; "
          f"screenshot {screenshot}")


if __name__ == "__main__":
    main()
