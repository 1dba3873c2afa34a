#!/usr/bin/env python3
"""Checks the walkthrough as a reader sees it: every page is rendered in headless Chromium and
screenshotted whole at 1280 px width (its height is measured in Chromium first: docs/build_pages.py
writes it to the DOM as data-dobshape-height, and the screenshot window is that tall), and its DOM (after MathJax had its time) is checked for

  - a figure that is missing (the marker docs/build_pages.py emits, or an <img> whose file is
    absent or not a PNG),
  - an equation left untypeset (raw \\f$ / \\f[ / \\( / \\[ in the visible text, no MathJax output
    on a page whose source has math, or a MathJax error element),
  - a block diagram (graphviz SVG) that is missing,
  - a page whose height was not measured (the screenshot would not show the whole page).

A figure that build_pages.py marks as optional (@FIGURE?@: class dobshape-optional-figure) may be
absent; each such absence is printed as a note, never silently passed.

Each Chromium run gets a new, empty profile directory.
usage: check_docs.py --html build/docs/html --pages build/docs/pages --shots DIR [--chromium chromium]
Exit status 1 when a check fails, 2 when Chromium cannot be run.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars"]
BUDGET_MS = 10000  # virtual time for MathJax 2 to load its jax and fonts from file:// and typeset
WIDTH = 1280
# Tallest screenshot window accepted (headless Chromium, software compositor): see screenshots().
MAX_SHOT_PX = 30000


def page_files(pages_dir):
    """(label, html file name, uses @FIGURES) for every walkthrough page."""
    out = []
    for name in sorted(os.listdir(pages_dir)):
        if not name.endswith(".md"):
            continue
        text = open(os.path.join(pages_dir, name)).read()
        m = re.search(r"\{#(\w+)\}", text)
        if not m:
            continue
        label = m.group(1)
        out.append((label, "index.html" if label == "mainpage" else label + ".html", "\\image html" in text
                    or "dobshape-missing-figure" in text or "dobshape-optional-figure" in text, name))
    return out


def chromium(binary, args, timeout=120):
    profile = tempfile.mkdtemp(prefix="dobshape-chromium-")
    try:
        return subprocess.run([binary] + FLAGS + ["--user-data-dir=" + profile] + args, capture_output=True,
                              text=True, timeout=timeout)
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def screenshots(binary, url, shots_dir, label, height, failures):
    """The whole page at WIDTH px: one window as tall as the page (measured), so that every figure
    of the page is in the PNG. A page taller than MAX_SHOT_PX fails: split it."""
    shot = os.path.join(shots_dir, label + ".png")
    if height > MAX_SHOT_PX:
        failures.append("%s: the page is %d px tall, more than the %d px a screenshot holds here" % (label, height,
                                                                                                MAX_SHOT_PX))
        height = MAX_SHOT_PX
    s = chromium(binary, ["--virtual-time-budget=%d" % BUDGET_MS, "--window-size=%d,%d" % (WIDTH, height),
                          "--screenshot=" + shot, url])
    if s.returncode != 0 or not is_png(shot):
        failures.append("%s: screenshot failed: %s" % (label, s.stderr.strip()[-300:]))
        return []
    return [shot]


def visible_text(dom):
    dom = re.sub(r"<script\b.*?</script>", " ", dom, flags=re.S | re.I)
    dom = re.sub(r"<style\b.*?</style>", " ", dom, flags=re.S | re.I)
    return re.sub(r"<[^>]+>", " ", dom)


def is_png(path):
    try:
        with open(path, "rb") as fh:
            return fh.read(8) == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 100
    except OSError:
        return False


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--html", required=True)
    ap.add_argument("--pages", required=True)
    ap.add_argument("--shots", required=True)
    ap.add_argument("--chromium", default="chromium")
    a = ap.parse_args()
    if shutil.which(a.chromium) is None:
        print("docs-check: '%s' not found (apt-get install -y chromium)" % a.chromium, file=sys.stderr)
        return 2
    os.makedirs(a.shots, exist_ok=True)
    failures = []
    notes = []
    pages = page_files(a.pages)
    if not pages:
        print("docs-check: no pages found in %s" % a.pages, file=sys.stderr)
        return 1
    for label, fname, has_fig, src_name in pages:
        path = os.path.abspath(os.path.join(a.html, fname))
        if not os.path.isfile(path):
            failures.append("%s: %s was not generated" % (label, fname))
            continue
        url = "file://" + path
        raw = open(path, encoding="utf-8").read()
        # Measured at the screenshot's width (the height depends on it).
        r = chromium(a.chromium, ["--virtual-time-budget=%d" % BUDGET_MS, "--window-size=%d,1000" % WIDTH, "--dump-dom",
                                  url])
        dom = r.stdout
        if r.returncode != 0 or "<html" not in dom.lower():
            failures.append("%s: chromium failed (%d): %s" % (label, r.returncode, r.stderr.strip()[-300:]))
            continue
        with open(os.path.join(a.shots, label + ".dom.html"), "w", encoding="utf-8") as fh:
            fh.write(dom)
        m = re.search(r'data-dobshape-height="(\d+)"', dom)
        if not m:
            failures.append("%s: the page height was not measured (no data-dobshape-height in the DOM)" % label)
            height = 2400
        else:
            height = int(m.group(1))
        shots = screenshots(a.chromium, url, os.path.abspath(a.shots), label, height, failures)
        # Equations.
        n_math = len(re.findall(r"\\\(|\\\[", raw))
        text = visible_text(dom)
        typeset = len(re.findall(r'<script type="math/tex', dom))
        if typeset < n_math:
            failures.append("%s: %d equations in the page, %d typeset by MathJax" % (label, n_math, typeset))
        for raw_marker in ("\\f$", "\\f[", "\\f]", "\\(", "\\)", "\\["):
            if raw_marker in text:
                failures.append("%s: untypeset math '%s' in the visible text" % (label, raw_marker))
                break
        if re.search(r'class="[^"]*(merror|MathJax_Error)', dom) or "Math Processing Error" in text:
            failures.append("%s: MathJax reported an error" % label)
        # Figures.
        if "dobshape-missing-figure" in dom:
            failures.append("%s: a figure is missing (not generated)" % label)
        imgs = re.findall(r'<img[^>]+src="([^"]+)"', dom)
        figs = [i for i in imgs if i.endswith(".png") and not i.startswith(("http", "data:")) and "/" not in i
                and not re.match(r"(closed|open|doc|folder|nav|sync|splitbar|tab)", i)]
        for i in figs:
            if not is_png(os.path.join(a.html, i)):
                failures.append("%s: figure %s is missing or not a PNG" % (label, i))
        optional = re.findall(r'class="dobshape-optional-figure"[^>]*>\s*Figure <code>([^<]+)</code>', dom)
        for o in optional:
            notes.append("%s: optional figure %s is not part of this build (shown as a note on the page)" % (label, o))
        if has_fig and not figs and "dobshape-missing-figure" not in dom and not optional:
            failures.append("%s: a figure page without any figure" % label)
        # Block diagrams (graphviz through Doxygen's \\dot): SVG files next to the page.
        svgs = [i for i in re.findall(r'<(?:iframe|img|object)[^>]+(?:src|data)="([^"]+\.svg)"', dom)
                if not i.startswith(("http", "data:")) and i != "doxygen.svg"]
        for i in svgs:
            fpath = os.path.join(a.html, i)
            if not (os.path.isfile(fpath) and "<svg" in open(fpath, encoding="utf-8", errors="replace").read(4000)):
                failures.append("%s: diagram %s is missing or not an SVG" % (label, i))
        src = open(os.path.join(a.pages, src_name), encoding="utf-8").read()
        if "\\dot" in src and not svgs:
            failures.append("%s: the page has a \\dot diagram but no SVG was rendered" % label)
        print("docs-check: %-14s equations %3d typeset %3d  figures %d  diagrams %d  height %5d px  screenshots %s" % (
            label, n_math, typeset, len(figs), len(svgs), height, ", ".join(os.path.relpath(x) for x in shots)))
    for n in notes:
        print("docs-check: note: " + n)
    for f in failures:
        print("docs-check: FAIL " + f, file=sys.stderr)
    print("docs-check: %d pages, %d failures" % (len(pages), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
