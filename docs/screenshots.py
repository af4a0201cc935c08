"""Headless screenshots of the built site, to check that its pages render in a real browser.

    python3 docs/screenshots.py [--site docs/_build/html] [--out docs/_screenshots] [--browser chromium]

Takes a PNG of the index and of one tutorial page with Chromium (Debian: ``apt-get install chromium``),
run headless and offline; prints the files it wrote. Exit status 2 when the site or the browser is missing,
1 when a screenshot was not written. Not part of CI (a browser is not a test dependency).
"""
from __future__ import annotations

import argparse
import pathlib
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
#: name -> (page, window size: tall enough for the tutorial's first figure)
PAGES = {"index": ("index.html", (1280, 1600)),
         "tutorial": ("auto_tutorials/plot_02_crack_under_pressure.html", (1280, 2600))}
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars"]


def shoot(browser: str, page: pathlib.Path, png: pathlib.Path, size=(1280, 1600), timeout=120) -> bool:
    """One page to one PNG; True when the PNG was written."""
    png.unlink(missing_ok=True)
    cmd = [browser, *FLAGS, f"--window-size={size[0]},{size[1]}", f"--screenshot={png}",
           "--virtual-time-budget=5000", page.resolve().as_uri()]
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=timeout, check=False)
    return png.exists() and png.stat().st_size > 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--site", default=str(HERE / "_build" / "html"), help="the built site (default docs/_build/html)")
    ap.add_argument("--out", default=str(HERE / "_screenshots"), help="where the PNGs go (default docs/_screenshots)")
    ap.add_argument("--browser", default="chromium", help="the browser's command (default chromium)")
    args = ap.parse_args(argv)
    site, out = pathlib.Path(args.site), pathlib.Path(args.out)
    browser = shutil.which(args.browser)
    if browser is None:
        print(f"error: --browser: {args.browser} not found (Debian: apt-get install chromium)", file=sys.stderr)
        return 2
    missing = [p for p, _ in PAGES.values() if not (site / p).exists()]
    if missing:
        print(f"error: --site: {site} lacks {', '.join(missing)} (build the site first)", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    ok = True
    for name, (rel, size) in PAGES.items():
        png = out / f"{name}.png"
        if shoot(browser, site / rel, png, size):
            print(png)
        else:
            print(f"error: {rel}: no screenshot written", file=sys.stderr)
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
