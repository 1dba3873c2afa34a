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

One headless Chromium renders every page (DevTools protocol on a pipe, each page in a new tab),
with a new, empty profile directory.
usage: check_docs.py --html build/docs/html --pages build/docs/pages --shots DIR [--chromium chromium]
Exit status 1 when a check fails, 2 when Chromium cannot be run.
"""
import argparse
import base64
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars"]
# Real time a page has to load and MathJax 2 to load its jax and fonts from file:// and typeset
# (about a second per page here; the limit only bounds a page that never finishes).
SETTLE_S = 20.0
# Pages rendered at a time (tabs of one Chromium, each in a browser context of its own): the
# machine's 2 cores. Measured on the 15 pages: 29 s one at a time, 26 s two at a time, against
# 71 s for the two Chromium starts per page this check made before.
PARALLEL = 2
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


class ChromiumError(Exception):
    pass


class Chromium:
    """One headless Chromium for the whole check, driven over the DevTools protocol on a pipe
    (--remote-debugging-pipe: commands are read from the child's fd 3, replies and events
    written to its fd 4, each a JSON text ended by a NUL byte). Starting Chromium costs about
    2 s here; one start instead of two per page is what makes the check take seconds, not a
    minute. Each page is opened in a new target (tab) and closed after it."""

    def __init__(self, binary, timeout=60.0):
        self.profile = tempfile.mkdtemp(prefix="dobshape-chromium-")
        self.timeout = timeout
        cmd_r, self.cmd_w = os.pipe()   # we write commands; Chromium reads them on fd 3
        self.res_r, res_w = os.pipe()   # Chromium writes on fd 4; we read
        def child_fds():
            # dup first, so that dup2 never meets its own number (dup2(3, 3) would keep the
            # close-on-exec flag and Chromium would start without its pipe).
            a, b = os.dup(cmd_r), os.dup(res_w)
            os.dup2(a, 3)
            os.dup2(b, 4)
        try:
            self.proc = subprocess.Popen([binary] + FLAGS + ["--user-data-dir=" + self.profile,
                                          "--remote-debugging-pipe", "about:blank"],
                                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                         stderr=subprocess.PIPE, close_fds=False, preexec_fn=child_fds)
        finally:
            os.close(cmd_r)
            os.close(res_w)
        self.next_id = 0
        self.replies = {}   # id -> reply, filled by the reader thread
        self.events = []    # events not yet waited for
        self.dead = None    # why the pipe ended, once it has
        self.cond = threading.Condition()
        self.reader = threading.Thread(target=self._read_loop, daemon=True)
        self.reader.start()

    def close(self):
        try:
            self.send("Browser.close", timeout=10)
        except (ChromiumError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.reader.join(timeout=10)
        for fd in (self.cmd_w, self.res_r):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self.profile, ignore_errors=True)

    def _read_loop(self):
        """The one reader of Chromium's pipe: replies go to self.replies by id, events to
        self.events; whoever waits is woken."""
        buf = b""
        while True:
            try:
                chunk = os.read(self.res_r, 1 << 20)
            except OSError as e:
                chunk, why = b"", str(e)
            else:
                why = "Chromium closed its pipe"
            if not chunk:
                with self.cond:
                    self.dead = why
                    self.cond.notify_all()
                return
            buf += chunk
            msgs = []
            while b"\0" in buf:
                m, buf = buf.split(b"\0", 1)
                msgs.append(json.loads(m))
            with self.cond:
                for m in msgs:
                    if "id" in m:
                        self.replies[m["id"]] = m
                    else:
                        self.events.append(m)
                self.cond.notify_all()

    def _wait(self, pick, timeout, what):
        deadline = time.monotonic() + (timeout or self.timeout)
        with self.cond:
            while True:
                got = pick()
                if got is not None:
                    return got
                if self.dead:
                    err = ""
                    if self.proc.poll() is not None and self.proc.stderr:
                        err = self.proc.stderr.read().decode(errors="replace").strip()[-300:]
                    raise ChromiumError("%s while waiting for %s %s" % (self.dead, what, err))
                left = deadline - time.monotonic()
                if left <= 0:
                    raise ChromiumError("no %s from Chromium within %.0f s" % (what, timeout or self.timeout))
                self.cond.wait(left)

    def send(self, method, params=None, session=None, timeout=None):
        """Sends one command and waits for its reply (thread-safe: pages render side by side)."""
        with self.cond:
            self.next_id += 1
            mid = self.next_id
            msg = {"id": mid, "method": method, "params": params or {}}
            if session:
                msg["sessionId"] = session
            os.write(self.cmd_w, json.dumps(msg).encode() + b"\0")
        m = self._wait(lambda: self.replies.pop(mid, None), timeout, "reply to " + method)
        if "error" in m:
            raise ChromiumError("%s: %s" % (method, m["error"].get("message", m["error"])))
        return m.get("result", {})

    def forget_events(self, session):
        """Drops the events of a closed page's session (nobody waits for them any more)."""
        with self.cond:
            self.events = [m for m in self.events if m.get("sessionId") != session]

    def wait_event(self, method, session, timeout=None):
        """Waits for an event of the session (or an earlier one already received)."""
        def pick():
            for i, m in enumerate(self.events):
                if m.get("method") == method and m.get("sessionId") == session:
                    del self.events[i]
                    return m.get("params", {})
            return None
        return self._wait(pick, timeout, "event " + method)

    def evaluate(self, session, expr, timeout=None):
        r = self.send("Runtime.evaluate", {"expression": expr, "returnByValue": True, "awaitPromise": True},
                      session, timeout)
        if "exceptionDetails" in r:
            raise ChromiumError("script failed: %s" % r["exceptionDetails"].get("text", "?"))
        return r["result"].get("value")

    def render(self, url, shot, settle_s=SETTLE_S):
        """Opens url at WIDTH x 1000, waits until the page has measured its height (after MathJax's
        queue: docs/build_pages.py), writes the screenshot to shot, taken in a viewport as tall as
        the page (capped at MAX_SHOT_PX), and returns (dom, height); height is None when the page
        never measured itself."""
        # A browser context of its own per page: pages of one context (all file://) share one
        # renderer process, whose main thread would typeset them one after the other.
        context = self.send("Target.createBrowserContext", {"disposeOnDetach": True})["browserContextId"]
        target = self.send("Target.createTarget", {"url": "about:blank", "browserContextId": context})["targetId"]
        session = None
        try:
            session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            metrics = {"width": WIDTH, "height": 1000, "deviceScaleFactor": 1, "mobile": False}
            self.send("Emulation.setDeviceMetricsOverride", metrics, session)
            self.send("Page.enable", {}, session)
            nav = self.send("Page.navigate", {"url": url}, session)
            if "errorText" in nav:
                raise ChromiumError("could not open %s: %s" % (url, nav["errorText"]))
            self.wait_event("Page.loadEventFired", session, settle_s)
            # The height attribute is written after the load event and MathJax's queue; a page
            # that never writes it is reported by the caller (height None).
            height = self.evaluate(session, """new Promise(function (done) {
                var t0 = Date.now();
                (function poll() {
                  var h = document.documentElement && document.readyState === 'complete'
                          && document.documentElement.getAttribute('data-dobshape-height');
                  // MathJax's "Typesetting math" box stays up ~1 s after it finished;
                  // the screenshot waits until it is hidden.
                  var msg = document.getElementById('MathJax_Message');
                  var busy = msg && msg.style.display !== 'none' && msg.offsetHeight > 0;
                  if (h && !busy) done(parseInt(h, 10));
                  else if (Date.now() - t0 > %d) done(null);
                  else setTimeout(poll, 50);
                })();
              })""" % int(settle_s * 1000), timeout=settle_s + 10)
            dom = self.evaluate(session, "document.documentElement.outerHTML")
            shot_h = min(height or 2400, MAX_SHOT_PX)
            metrics["height"] = shot_h
            self.send("Emulation.setDeviceMetricsOverride", metrics, session)
            # Let the resize handlers of Doxygen's layout run and the new frame paint.
            self.evaluate(session, "new Promise(function (r) { requestAnimationFrame(function () {"
                                   " requestAnimationFrame(function () { setTimeout(r, 50); }); }); })")
            png = self.send("Page.captureScreenshot", {"format": "png"}, session)["data"]
            with open(shot, "wb") as fh:
                fh.write(base64.b64decode(png))
            return dom or "", height
        finally:
            try:
                self.send("Target.closeTarget", {"targetId": target})
                self.send("Target.disposeBrowserContext", {"browserContextId": context})
            except ChromiumError:
                pass
            if session:
                self.forget_events(session)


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
    try:
        browser = Chromium(a.chromium)
    except OSError as e:
        print("docs-check: Chromium cannot be run: %s" % e, file=sys.stderr)
        return 2
    try:
        browser.send("Browser.getVersion", timeout=30)
    except (ChromiumError, OSError) as e:
        browser.close()
        print("docs-check: Chromium cannot be run: %s" % e, file=sys.stderr)
        return 2
    try:
        return check_pages(a, pages, browser, failures, notes)
    finally:
        browser.close()


def page_paths(a, label, fname):
    """The page's html file and its screenshot, as absolute paths."""
    return os.path.abspath(os.path.join(a.html, fname)), os.path.join(os.path.abspath(a.shots), label + ".png")


def check_pages(a, pages, browser, failures, notes):
    # PARALLEL pages at a time, in tabs of the one Chromium; the checks below read the
    # results in page order.
    pool = ThreadPoolExecutor(max_workers=PARALLEL)
    rendered = {}
    for label, fname, _, _ in pages:
        path, shot = page_paths(a, label, fname)
        if os.path.exists(shot):
            os.remove(shot)
        if os.path.isfile(path):
            rendered[label] = pool.submit(browser.render, "file://" + path, shot)
    try:
        return check_rendered(a, pages, rendered, failures, notes)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def check_rendered(a, pages, rendered, failures, notes):
    for label, fname, has_fig, src_name in pages:
        path, shot = page_paths(a, label, fname)
        if not os.path.isfile(path):
            failures.append("%s: %s was not generated" % (label, fname))
            continue
        raw = open(path, encoding="utf-8").read()
        try:
            dom, height = rendered[label].result()
        except (ChromiumError, OSError) as e:
            failures.append("%s: chromium failed: %s" % (label, e))
            continue
        if "<html" not in dom.lower():
            failures.append("%s: chromium returned no document" % label)
            continue
        with open(os.path.join(a.shots, label + ".dom.html"), "w", encoding="utf-8") as fh:
            fh.write(dom)
        if height is None:
            failures.append("%s: the page height was not measured (no data-dobshape-height in the DOM)" % label)
            height = 2400
        elif height > MAX_SHOT_PX:
            failures.append("%s: the page is %d px tall, more than the %d px a screenshot holds here" % (
                label, height, MAX_SHOT_PX))
        shots = [shot] if is_png(shot) else []
        if not shots:
            failures.append("%s: screenshot failed" % label)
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
