#!/usr/bin/env python3
"""Expands the walkthrough pages (docs/pages/*.md) into the build tree for Doxygen.

Nothing of the ledger is retyped: every table, box and number is generated from build/ledger.json
(or from the generators' data under build/data) here. Placeholders alone on a line:

  @SUMMARY@              reproduction counts per row kind and the table of the paper's claims
  @LEDGER_TABLE@         the whole ledger: the paper's claims (by section), the other kinds collapsible
  @ROWS_SOURCE:<text>@   ledger rows whose source contains <text> (e.g. "Fig. 5"; "Fig. 5|Eq. (15)" for
                         either), grouped the same way
  @ROWS_ID:<prefix>@     ledger rows whose id starts with <prefix> ("a_|b_" for either)
  @BOX:<id>,<id>,...@    a small paper-vs-ours box of those rows (the headline numbers of a page)
  @FIGURE:<name>|<caption>@   \\image html <figures>/<name>.png with a one-sentence caption, or a
                         visible "missing figure" marker that `make docs-check` rejects
  @FIGURE?:<name>|<caption>@  the same for a figure that may not exist yet: while no figures/<name>.gp
                         draws it, a visible note of class dobshape-optional-figure (docs-check accepts
                         it, and says so); once the script exists, the PNG is required as for @FIGURE@
  @FIGURES:<name>@       every <figures>/<name>*.png (name followed by a non-digit), captioned by name
  @DATA_TABLE:<file>@    the Markdown table a generator wrote to build/data/<file>, inserted as it is

and anywhere in a line:

  @VALUE:<id>[:<digits>]@   ours of ledger row <id> (significant digits, default 4)
  @PAPER:<id>[:<digits>]@   the paper's value of row <id>
  @VERDICT:<id>@            the computed verdict of row <id>, linked to the row
  @DATA:<file>:<key.path>[:<digits>]@   a number from build/data/<file> (JSON); [name] in the path
                            picks the list element with that "name": baseline.json:loops[no DOB].s_peak_db

Every page gets previous/next links in the reading order (the numbered \\ref list under "## Pages"
on the main page), and the side tree lists the pages in that order (a Doxygen layout file written
to DIR/DoxygenLayout.xml from --layout-in).

Checks (exit status 1, before Doxygen runs): an unknown placeholder or ledger id; a "not
reproduced" paper row whose note gives no reason ("Why: ...") and names no forensics row.

usage: build_pages.py --pages docs/pages --ledger build/ledger.json --figures build/figures
                      --data build/data --out DIR [--layout-in default-layout.xml]
Also writes DIR/summary.md.txt: the summary as a Markdown table, for the README.
"""
import argparse
import html
import json
import os
import re
import sys

MISSING_CLASS = "dobshape-missing-figure"
OPTIONAL_CLASS = "dobshape-optional-figure"

# The reading order of the pages is the order of the \ref list in the "## Pages" section of the main
# page (index.md); every page must be in it. Figure pages run Q -> S -> step -> mu.

# Display of the row kinds: heading of the group, in table order after the paper's claims.
KIND_GROUPS = [
    ("paper", "Claims of the paper, computed from its printed data"),
    ("input", "Inputs restated (not results; out of the reproduction counts)"),
    ("calibrated", "Calibrated on a printed value (not a test; out of the reproduction counts)"),
    ("forensics", "Forensics: tested explanations (hypotheses, none adopted)"),
    ("reconstructed", "The reconstructed design (ours): which stated outcomes other weights meet"),
    ("invariant", "Invariants: properties of our own computation that must hold"),
]
PASS_WORD = {"paper": "reproduced", "invariant": "holds", "forensics": "hypothesis fits", "reconstructed": "met",
             "input": "input as printed", "calibrated": "calibrated"}

STYLE = """<style>
table.dobshape-ledger { border-collapse: collapse; width: 100%; table-layout: fixed; font-size: 90%; }
table.dobshape-ledger th, table.dobshape-ledger td { border: 1px solid #c4cfe5; padding: 3px 6px;
  vertical-align: top; overflow-wrap: anywhere; }
table.dobshape-ledger th { background: #e8edf7; color: #000; text-align: left; }
table.dobshape-ledger col.c-id { width: 19%; } table.dobshape-ledger col.c-q { width: 36%; }
table.dobshape-ledger col.c-cmp { width: 30%; } table.dobshape-ledger col.c-v { width: 15%; }
table.dobshape-ledger tr.row td { border-bottom: none; }
table.dobshape-ledger tr.note td { border-top: none; color: #333; font-size: 92%; background: #fafbfd; }
table.dobshape-ledger tr:target td, table.dobshape-ledger tr.row:target + tr.note td { background: #fff6cc; }
.dobshape-ledger .ok { color: #15661d; } .dobshape-ledger .nok { color: #a31515; }
.dobshape-ledger .other { color: #444; }
.dobshape-ledger small.src { color: #555; }
details.dobshape-group { margin: 0.8em 0; } details.dobshape-group > summary { cursor: pointer; font-weight: bold; }
table.dobshape-box { border-collapse: collapse; margin: 0.6em 0 1em 0; font-size: 95%; }
table.dobshape-box th, table.dobshape-box td { border: 1px solid #c4cfe5; padding: 3px 8px; text-align: left; }
table.dobshape-box th { background: #e8edf7; color: #000; }
table.dobshape-box caption { text-align: left; font-weight: bold; padding-bottom: 3px; }
.dobshape-box .ok { color: #15661d; font-weight: bold; } .dobshape-box .nok { color: #a31515; font-weight: bold; }
.dobshape-box .other { color: #444; font-weight: bold; }
div.dobshape-nav { margin: 0.3em 0 0.8em 0; padding: 4px 8px; background: #f2f5fa; border: 1px solid #dde3ee; }
div.dobshape-nav span.next { float: right; }
</style>
<script>
/* A link to a row inside a collapsed group opens the group. */
function dobshapeOpenTarget() {
  var id = decodeURIComponent(location.hash.slice(1)); if (!id) return;
  var el = document.getElementById(id); if (!el) return;
  for (var p = el.parentElement; p; p = p.parentElement) if (p.tagName === 'DETAILS') p.open = true;
  el.scrollIntoView();
}
window.addEventListener('hashchange', dobshapeOpenTarget);
window.addEventListener('load', dobshapeOpenTarget);
/* The height of the whole page (the side tree layout scrolls #doc-content, not the window), written
   to the DOM for `make docs-check`, which screenshots each page whole in a window of that height. */
function dobshapeMeasure() {
  var doc = document.getElementById('doc-content'), top = document.getElementById('top');
  var h = document.documentElement.scrollHeight;
  if (doc) h = Math.max(h, (top ? top.offsetHeight : 0) + doc.scrollHeight + 40);
  document.documentElement.setAttribute('data-dobshape-height', String(h));
}
window.addEventListener('load', function () {
  if (window.MathJax && MathJax.Hub) MathJax.Hub.Queue(dobshapeMeasure); else dobshapeMeasure();
});
</script>"""


class PageError(Exception):
    pass


def fmt(v, digits=6):
    if v is None or (isinstance(v, float) and v != v):
        return "n/a"
    if isinstance(v, float) and v == int(v) and abs(v) < 1e15:
        return "%d" % int(v)
    return "%.*g" % (digits, v)


def verdict_of(c):
    """The verdict as the ledger tool computed it (src/report/ledger.cpp); never recomputed here."""
    return c.get("verdict", "n/a")


def passes(c):
    return bool(c.get("passes", verdict_of(c) == PASS_WORD.get(c.get("kind", "paper"))))


def verdict_class(c):
    if c.get("kind", "paper") not in ("paper", "invariant", "forensics", "reconstructed"):
        return "other"
    return "ok" if passes(c) else "nok"


# --- section order ------------------------------------------------------------------------------

def section_key(c):
    """(section, figure or equation number) of a row's source, so that tables follow the paper."""
    src = c.get("source", "")
    m = re.search(r"Sec\. (\d)", src)
    fig = re.search(r"Fig\. (\d+)", src)
    eq = re.search(r"Eqs?\. \((\d+)\)", src)
    if m:
        sec = int(m.group(1))
    elif fig:
        sec = 3 if int(fig.group(1)) <= 5 else 4
    elif eq:
        sec = 2 if int(eq.group(1)) <= 10 else 3
    elif "Proposition" in src or "App. A" in src:
        sec = 2
    else:
        sec = 9
    sub = int(fig.group(1)) if fig else (int(eq.group(1)) / 100.0 if eq else 0)
    return (sec, sub)


def sort_rows(rows):
    return [c for _, c in sorted(enumerate(rows), key=lambda ic: (section_key(ic[1]), ic[0]))]


# --- links in text ------------------------------------------------------------------------------

class Linker:
    """Turns ledger ids mentioned in a note into links to their rows (ledger.html#ledger-<id>)
    and every reading "(a)" / "(b)" of Fig. 3 into a link to the Fig. 3 page."""

    def __init__(self, claims):
        self.ids = {c["id"]: c for c in claims}
        names = sorted(self.ids, key=len, reverse=True)
        self.id_re = re.compile(r"(?<![\w`])(" + "|".join(re.escape(n) for n in names) + r")(?!\w)") if names else None

    def row_href(self, cid):
        return "ledger.html#ledger-" + cid

    def __call__(self, text, ids=True):
        t = html.escape(text, quote=False)
        if ids and self.id_re:
            t = self.id_re.sub(lambda m: '<a href="%s"><code>%s</code></a>' % (self.row_href(m.group(1)), m.group(1)), t)
        # "(a)" / "(b)" not glued to a figure number ("Fig. 4(a)" stays as it is).
        t = re.sub(r"(?<![0-9A-Za-z])\((a|b)\)", lambda m: '<a href="fig3.html#reading_%s" title="Fig. 3, reading (%s)">(%s)</a>'
                   % (m.group(1), m.group(1), m.group(1)), t)
        return t


# --- the comparison in words --------------------------------------------------------------------

def comparison_words(c, digits=4):
    """E.g. "paper ≤ 1, ours 10.03 → not reproduced"."""
    unit = (" " + c["unit"]) if c.get("unit") else ""
    p, t = c.get("paper"), c.get("tolerance")
    comp = str(c.get("comparison", "within")).lower()
    tol = fmt(t, 3)
    if comp == "at_most":
        paper = "≤ %s%s" % (fmt(p), unit) + (" (+%s)" % tol if t else "")
    elif comp == "at_least":
        paper = "≥ %s%s" % (fmt(p), unit) + (" (−%s)" % tol if t else "")
    else:
        paper = "%s%s" % (fmt(p), unit) + (" ± %s" % tol if t else " exactly")
    who = "paper" if c.get("kind", "paper") in ("paper", "input", "calibrated") else "target"
    return "%s %s, ours %s%s → %s" % (who, paper, fmt(c.get("reproduced"), digits), unit, verdict_of(c))


def tolerance_words(c):
    comp = str(c.get("comparison", "within")).lower()
    t = fmt(c.get("tolerance"), 3)
    sym = {"at_most": "ours ≤ paper + " + t, "at_least": "ours ≥ paper − " + t}.get(comp, "|ours − paper| ≤ " + t)
    return sym


# --- tables -------------------------------------------------------------------------------------

def row_html(c, link, anchor=True, notes=True):
    unit = (" [" + html.escape(c["unit"]) + "]") if c.get("unit") else ""
    rid = ' id="ledger-%s"' % html.escape(c["id"]) if anchor else ""
    expected = ""
    if c.get("expected_verdict") and c["expected_verdict"] != verdict_of(c):
        expected = ' <b class="nok">(expected: %s)</b>' % html.escape(c["expected_verdict"])
    head = ('<tr class="row"%s><td><a href="%s"><code>%s</code></a><br><small class="src">%s</small></td>'
            "<td>%s%s</td><td>%s</td><td class=\"%s\"><b>%s</b>%s</td></tr>"
            % (rid, link.row_href(c["id"]), html.escape(c["id"]), link(c.get("source", ""), ids=False),
               link(c.get("quantity", ""), ids=False),
               unit, link(comparison_words(c)), verdict_class(c), html.escape(verdict_of(c)), expected))
    note = "<b>Tolerance</b> (%s): %s." % (html.escape(tolerance_words(c)), link(c.get("tolerance_reason", "") or "none given"))
    if c.get("note"):
        note += " <b>Note:</b> " + link(c["note"])
    if not notes:
        return head.replace('<tr class="row"', "<tr", 1)
    return head + '\n<tr class="note"><td colspan="4">%s</td></tr>' % note


def one_table(rows, link, anchors, notes=True):
    h = ['<table class="doxtable dobshape-ledger"><colgroup><col class="c-id"><col class="c-q"><col class="c-cmp">'
         '<col class="c-v"></colgroup>',
         "<tr><th>row and source</th><th>quantity</th><th>paper vs ours (comparison)</th><th>verdict</th></tr>"]
    for c in rows:
        h.append(row_html(c, link, anchor=c["id"] not in anchors, notes=notes))
        anchors.add(c["id"])
    h.append("</table>")
    return "\n".join(h)


def grouped_tables(rows, link, anchors, open_paper=True):
    """The paper's claims first (sorted by section, open); every other kind in its own collapsible group,
    except that without paper rows the forensics or reconstructed rows are the subject and stay open."""
    if not rows:
        return "<p><em>No ledger rows for this section.</em></p>"
    out = []
    for kind, title in KIND_GROUPS:
        rs = sort_rows([c for c in rows if c.get("kind", "paper") == kind])
        if not rs:
            continue
        npass = sum(1 for c in rs if passes(c))
        words = "%d %s, %d %s" % (npass, PASS_WORD[kind], len(rs) - npass, fail_word(rs, kind))
        has_paper = any(c.get("kind", "paper") == "paper" for c in rows)
        if (kind == "paper" and open_paper) or (not has_paper and kind not in ("invariant", "input", "calibrated")):
            out.append("<p><b>%s</b> (%d rows: %s)</p>" % (html.escape(title), len(rs), html.escape(words)))
            out.append(one_table(rs, link, anchors))
        else:
            out.append('<details class="dobshape-group"><summary>%s — %d rows: %s</summary>'
                       % (html.escape(title), len(rs), html.escape(words)))
            out.append(one_table(rs, link, anchors))
            out.append("</details>")
    return "\n".join(out)


def fail_word(rows, kind):
    for c in rows:
        if not passes(c):
            return verdict_of(c)
    return {"paper": "not reproduced", "invariant": "fail", "forensics": "do not fit (not adopted)",
            "reconstructed": "not met", "input": "differ", "calibrated": "missed"}[kind]


def box(ids, claims_by_id, link):
    h = ['<table class="dobshape-box"><caption>Paper vs ours (generated from the ledger)</caption>',
         "<tr><th>row</th><th>quantity</th><th>paper</th><th>ours</th><th>verdict</th></tr>"]
    for cid in ids:
        c = claims_by_id[cid]
        unit = (" " + html.escape(c["unit"])) if c.get("unit") else ""
        comp = str(c.get("comparison", "within")).lower()
        rel = {"at_most": "≤ ", "at_least": "≥ "}.get(comp, "")
        h.append('<tr><td><a href="%s"><code>%s</code></a></td><td>%s</td><td>%s%s%s</td><td>%s%s</td>'
                 '<td class="%s">%s</td></tr>'
                 % (link.row_href(cid), html.escape(cid), link(short_quantity(c), ids=False), rel, fmt(c.get("paper")), unit,
                    fmt(c.get("reproduced"), 4), unit, verdict_class(c), html.escape(verdict_of(c))))
    h.append("</table>")
    return "\n".join(h)


def short_quantity(c):
    q = c.get("quantity", "")
    q = re.split(r"(?<=[a-z)]): ", q)[0]
    return q if len(q) <= 110 else q[:107].rsplit(" ", 1)[0] + " …"


def htmlonly(s):
    return "\\htmlonly\n" + s + "\n\\endhtmlonly\n"


# --- summary ------------------------------------------------------------------------------------

def counts_sentence(claims):
    parts = []
    for kind, _ in KIND_GROUPS:
        rs = [c for c in claims if c.get("kind", "paper") == kind]
        if not rs:
            continue
        npass = sum(1 for c in rs if passes(c))
        parts.append((kind, len(rs), npass, len(rs) - npass, fail_word(rs, kind)))
    return parts


def summary(claims, link, anchors):
    parts = counts_sentence(claims)
    paper = [p for p in parts if p[0] == "paper"]
    head = "<p><b>%d</b> ledger rows." % len(claims)
    if paper:
        _, n, npass, nfail, _ = paper[0]
        head += (" The reproduction counts: <b>%d</b> claims of the paper computed from its printed data, "
                 "<b>%d</b> reproduced, <b>%d</b> not reproduced." % (n, npass, nfail))
    others = ["%d %s rows (%d %s, %d %s)" % (n, k, npass, PASS_WORD[k], nfail, fw) for k, n, npass, nfail, fw in parts
              if k != "paper"]
    if others:
        head += (" Out of these counts: " + "; ".join(others) +
                 '; every row is on the <a href="ledger.html">ledger page</a>.')
    head += "</p>"
    rows = sort_rows([c for c in claims if c.get("kind", "paper") == "paper"])
    head += ("<p>Each row links to its entry on the ledger page, with the tolerance and its reason and a note "
             "with the measured numbers (and, for a row that does not reproduce, why).</p>")
    return head + one_table(rows, link, anchors, notes=False)


def summary_md(claims):
    """The summary as a Markdown table (for the README): the paper's claims from the printed data."""
    rows = sort_rows([c for c in claims if c.get("kind", "paper") == "paper"])
    out = ["| id | source | quantity | paper | ours | comparison | verdict |", "|---|---|---|---|---|---|---|"]
    esc = lambda s: s.replace("|", "\\|")
    for c in rows:
        unit = (" [" + c["unit"] + "]") if c.get("unit") else ""
        out.append("| `%s` | %s | %s%s | %s | %s | %s | %s |" % (
            c["id"], esc(c.get("source", "")), esc(c.get("quantity", "")), esc(unit), fmt(c.get("paper")),
            fmt(c.get("reproduced")), esc(comparison_words(c)), verdict_of(c)))
    n_rep = sum(1 for c in rows if passes(c))
    others = ["%d %s" % (n, k) for k, n, _, _, _ in counts_sentence(claims) if k != "paper"]
    out.append("")
    out.append("%d claims of the paper computed from its printed data: %d reproduced, %d not reproduced. Out of these "
               "counts: %s rows (generated from build/ledger.json by docs/build_pages.py)."
               % (len(rows), n_rep, len(rows) - n_rep, ", ".join(others)))
    return "\n".join(out) + "\n"


# --- the reason check ---------------------------------------------------------------------------

def unexplained(claims):
    """Paper rows that do not reproduce and whose note neither says why ("Why:") nor names a forensics row."""
    forensic = [c["id"] for c in claims if c.get("kind") == "forensics"]
    bad = []
    for c in claims:
        if c.get("kind", "paper") != "paper" or passes(c):
            continue
        note = c.get("note", "")
        if "Why:" in note and len(note.split("Why:", 1)[1].strip()) > 10:
            continue
        if any(re.search(r"(?<!\w)" + re.escape(f) + r"(?!\w)", note) for f in forensic):
            continue
        bad.append(c["id"])
    return bad


# --- figures ------------------------------------------------------------------------------------

def caption_text(s):
    if '"' in s:
        raise PageError('a caption may not contain a double quote: %s' % s)
    return s.strip()


def figure(name, caption, figdir, optional=False):
    path = os.path.join(figdir, name + ".png")
    if os.path.isfile(path):
        return "\\image html %s.png \"%s\"\n" % (name, caption_text(caption))
    if optional:
        return htmlonly('<div class="%s" style="border:1px dashed #888;padding:0.6em;color:#444">'
                        "Figure <code>%s</code> (%s) is not part of this build: no %s.png was generated.</div>"
                        % (OPTIONAL_CLASS, html.escape(name), html.escape(caption), html.escape(name)))
    return htmlonly('<div class="%s" style="border:2px solid #c00;padding:1em;color:#c00">'
                    "Figure <code>%s</code> has not been generated (no %s/%s.png).</div>"
                    % (MISSING_CLASS, html.escape(name), html.escape(os.path.basename(figdir)), html.escape(name)))


def figures(name, figdir):
    pat = re.compile(r"^" + re.escape(name) + r"([^0-9].*)?\.png$")
    files = sorted(f for f in (os.listdir(figdir) if os.path.isdir(figdir) else []) if pat.match(f))
    if not files:
        return figure(name, name, figdir)
    return "\n".join("\\image html %s \"%s\"\n" % (f, f[:-4]) for f in files)


# --- inline values ------------------------------------------------------------------------------

def data_value(datadir, fname, path):
    try:
        with open(os.path.join(datadir, fname)) as fh:
            v = json.load(fh)
    except (OSError, ValueError) as e:
        raise PageError("@DATA:%s@: cannot read %s: %s" % (fname, fname, e))
    # key.key.3.key, and [text] picks the element of a list whose "name" is text: loops[no DOB].s_peak_db
    for key, name in re.findall(r"([^.\[\]]+)|\[([^\]]+)\]", path):
        if name:
            hits = [e for e in v if isinstance(e, dict) and e.get("name") == name] if isinstance(v, list) else []
            if len(hits) != 1:
                raise PageError("@DATA:%s:%s@: no single element named '%s'" % (fname, path, name))
            v = hits[0]
        elif isinstance(v, list) and key.isdigit() and int(key) < len(v):
            v = v[int(key)]
        elif isinstance(v, dict) and key in v:
            v = v[key]
        else:
            raise PageError("@DATA:%s:%s@: no key %s" % (fname, path, key))
    if not isinstance(v, (int, float)):
        raise PageError("@DATA:%s:%s@: not a number" % (fname, path))
    return v


def inline(line, claims_by_id, datadir, link):
    def row(cid):
        if cid not in claims_by_id:
            raise PageError("unknown ledger id '%s'" % cid)
        return claims_by_id[cid]

    def val(m):
        what, cid, digits = m.group(1), m.group(2), int(m.group(3) or 4)
        c = row(cid)
        return fmt(c.get("reproduced" if what == "VALUE" else "paper"), digits)

    line = re.sub(r"@(VALUE|PAPER):(\w+)(?::(\d+))?@", val, line)
    line = re.sub(r"@VERDICT:(\w+)@", lambda m: "[%s](%s)" % (verdict_of(row(m.group(1))), link.row_href(m.group(1))), line)
    line = re.sub(r"@DATA:([\w.]+):([^@:]+)(?::(\d+))?@",
                  lambda m: fmt(data_value(datadir, m.group(1), m.group(2)), int(m.group(3) or 4)), line)
    if re.search(r"@(VALUE|PAPER|VERDICT|DATA):", line):
        raise PageError("malformed inline placeholder in: %s" % line.strip())
    return line


# --- navigation ---------------------------------------------------------------------------------

def page_title(text):
    m = re.match(r"#\s+(.*?)\s*\{#(\w+)\}", text)
    return (m.group(2), m.group(1)) if m else (None, None)


def nav_block(label, order):
    if label not in order:
        return ""
    i = order.index(label)
    prev = "\\ref %s \"← %s\"" % (order[i - 1], "previous") if i > 0 else ""
    nxt = "\\ref %s \"%s →\"" % (order[i + 1], "next") if i + 1 < len(order) else ""
    parts = []
    if prev:
        parts.append("%s: \\ref %s" % (prev, order[i - 1]))
    if label != "mainpage":
        parts.append("up: \\ref mainpage \"contents\"")
    if nxt:
        parts.append("%s: \\ref %s" % (nxt, order[i + 1]))
    return "\n<div class=\"dobshape-nav\">%s</div>\n\n" % " &nbsp;|&nbsp; ".join(parts)


def reading_order(texts):
    """mainpage, then the labels of the \\ref list under "## Pages" of the main page."""
    for text in texts.values():
        if page_title(text)[0] == "mainpage":
            m = re.search(r"^## Pages\s*$(.*?)(?=^## |\Z)", text, flags=re.M | re.S)
            if not m:
                raise PageError("the main page has no '## Pages' section")
            return ["mainpage"] + re.findall(r"^\s*\d+\.\s+\\ref (\w+)", m.group(1), flags=re.M)
    raise PageError("no main page")


def write_layout(layout_in, out_path, order, titles):
    with open(layout_in) as fh:
        s = fh.read()
    tabs = "".join('\n    <tab type="user" url="@ref %s" title="%s"/>' % (lab, html.escape(titles[lab], quote=True))
                   for lab in order if lab != "mainpage")
    key = '<tab type="mainpage" visible="yes" title=""/>'
    if key not in s:
        raise PageError("layout %s: no mainpage tab" % layout_in)
    s = s.replace(key, key + tabs, 1)
    # The pages are listed one by one above; the automatic "Related Pages" list would repeat them.
    s = s.replace('<tab type="pages" visible="yes"', '<tab type="pages" visible="no"', 1)
    with open(out_path, "w") as fh:
        fh.write(s)


# --- main ---------------------------------------------------------------------------------------

def expand(name, text, claims, claims_by_id, link, a, order):
    anchors = set()
    out = []
    label, _ = page_title(text)
    first_heading_done = False
    style_done = False

    def emit_html(s):
        nonlocal style_done
        if not style_done:
            s = STYLE + "\n" + s
            style_done = True
        out.append(htmlonly(s))

    for line in text.splitlines(keepends=True):
        s = line.strip()
        m = re.fullmatch(r"@(\w+\??)(?::(.*))?@", s)
        if not m:
            out.append(inline(line, claims_by_id, a.data, link))
            if not first_heading_done and re.match(r"#\s", line):
                first_heading_done = True
                out.append(nav_block(label, order))
            continue
        key, arg = m.group(1), m.group(2)
        if key == "SUMMARY":
            emit_html(summary(claims, link, anchors))
        elif key == "LEDGER_TABLE":
            emit_html(grouped_tables(claims, link, anchors))
        elif key == "ROWS_SOURCE":
            alts = [x for x in arg.split("|") if x]
            emit_html(grouped_tables([c for c in claims if any(x in c.get("source", "") for x in alts)
                                      and c["id"] not in anchors], link, anchors))
        elif key == "ROWS_ID":
            prefixes = tuple(x for x in arg.split("|") if x)
            emit_html(grouped_tables([c for c in claims if c["id"].startswith(prefixes) and c["id"] not in anchors],
                                     link, anchors))
        elif key == "BOX":
            ids = [i.strip() for i in arg.split(",") if i.strip()]
            for i in ids:
                if i not in claims_by_id:
                    raise PageError("@BOX@: unknown ledger id '%s'" % i)
            emit_html(box(ids, claims_by_id, link))
        elif key in ("FIGURE", "FIGURE?"):
            if "|" not in (arg or ""):
                raise PageError("@%s:name|caption@ needs a caption" % key)
            fname, cap = arg.split("|", 1)
            fname = fname.strip()
            # Optional only while no script draws it: once figures/<name>.gp exists, its PNG is required.
            optional = key == "FIGURE?" and not os.path.isfile(os.path.join(a.scripts, fname + ".gp"))
            out.append(figure(fname, cap, a.figures, optional=optional))
        elif key == "FIGURES":
            out.append(figures(arg, a.figures))
        elif key == "DATA_TABLE":
            try:
                with open(os.path.join(a.data, arg)) as fh:
                    out.append("\n" + fh.read() + "\n")
            except OSError as e:
                raise PageError("@DATA_TABLE:%s@: cannot read it: %s" % (arg, e))
        else:
            raise PageError("unknown placeholder %s" % s)
    if label in order:
        out.append("\n" + nav_block(label, order))
    if not style_done:
        out.append(htmlonly(STYLE))
    return "".join(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pages", required=True)
    ap.add_argument("--ledger", required=True)
    ap.add_argument("--figures", required=True)
    ap.add_argument("--data", default="build/data")
    ap.add_argument("--scripts", default="figures", help="the gnuplot scripts (figures/*.gp)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--layout-in", default=None)
    a = ap.parse_args()
    try:
        with open(a.ledger) as fh:
            claims = json.load(fh)["claims"]
    except (OSError, ValueError, KeyError) as e:
        print("build_pages: cannot read the ledger %s: %s (run make check first)" % (a.ledger, e), file=sys.stderr)
        return 2
    claims_by_id = {c["id"]: c for c in claims}
    link = Linker(claims)
    bad = unexplained(claims)
    if bad:
        for b in bad:
            print("build_pages: paper row '%s' is not reproduced and its note gives no reason: write 'Why: ...' in its "
                  "note or name the forensics row that explains it" % b, file=sys.stderr)
        return 1
    texts = {}
    titles = {}
    for name in sorted(os.listdir(a.pages)):
        if name.endswith(".md"):
            with open(os.path.join(a.pages, name)) as fh:
                texts[name] = fh.read()
            lab, title = page_title(texts[name])
            if lab:
                titles[lab] = title
    try:
        order = reading_order(texts)
    except PageError as e:
        print("build_pages: %s" % e, file=sys.stderr)
        return 1
    missing = sorted(set(titles) - set(order))
    unknown = sorted(set(order) - set(titles))
    if missing or unknown:
        print("build_pages: the main page's list of pages (## Pages) misses %s, or names pages that do not exist: %s"
              % (", ".join(missing) or "none", ", ".join(unknown) or "none"), file=sys.stderr)
        return 1
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "summary.md.txt"), "w") as fh:
        fh.write(summary_md(claims))
    try:
        for name, text in texts.items():
            result = expand(name, text, claims, claims_by_id, link, a, order)
            tmp = os.path.join(a.out, name + ".tmp")
            with open(tmp, "w") as fh:
                fh.write(result)
            os.replace(tmp, os.path.join(a.out, name))
        if a.layout_in:
            write_layout(a.layout_in, os.path.join(a.out, "DoxygenLayout.xml"), order, titles)
    except PageError as e:
        print("build_pages: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
