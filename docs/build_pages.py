#!/usr/bin/env python3
"""Expands the walkthrough pages (docs/pages/*.md) into the build tree for Doxygen.

Nothing of the ledger is retyped: every table is generated from build/ledger.json here.
Placeholders, each alone on a line:

  @SUMMARY@              reproduction summary (counts and the table of paper claims)
  @LEDGER_TABLE@         the whole ledger
  @ROWS_SOURCE:<text>@   ledger rows whose source contains <text> (e.g. "Fig. 5")
  @ROWS_ID:<prefix>@     ledger rows whose id starts with <prefix>
  @FIGURES:<name>@       \\image html for every <figures>/<name>*.png (name followed by a non-digit),
                         or a visible "missing figure" marker that `make docs-check` rejects

usage: build_pages.py --pages docs/pages --ledger build/ledger.json --figures build/figures --out DIR
Also writes DIR/summary.md.txt: the summary as a Markdown table, for the README.
"""
import argparse
import html
import json
import os
import re
import sys

MISSING_CLASS = "dobshape-missing-figure"


def fmt(v):
    if v is None or (isinstance(v, float) and v != v):
        return "n/a"
    return "%.6g" % v


def cmp_symbol(c):
    return {"within": "±", "at_most": "≤ +", "at_least": "≥ −"}.get(str(c.get("comparison", "")).lower(), "±")


def verdict(c):
    """The verdict as the ledger tool computes it (src/report/ledger.cpp), for display only."""
    p, r, t = c.get("paper"), c.get("reproduced"), c.get("tolerance")
    if r is None or p is None or t is None or r != r:
        return "not reproduced"
    comp = str(c.get("comparison", "")).lower()
    if comp == "at_most":
        ok = r <= p + t
    elif comp == "at_least":
        ok = r >= p - t
    else:
        ok = abs(r - p) <= t
    return "reproduced" if ok else "not reproduced"


def rows_table(rows, full=True):
    if not rows:
        return "<p><em>No ledger rows yet for this section.</em></p>"
    h = ['<table class="doxtable dobshape-ledger">', "<tr><th>id</th><th>source</th><th>quantity</th><th>paper</th>"
         "<th>ours</th><th>tolerance</th><th>verdict</th>" + ("<th>note</th>" if full else "") + "</tr>"]
    for c in rows:
        v = c.get("verdict") or verdict(c)
        cls = "ok" if v == "reproduced" else "nok"
        unit = (" [" + c["unit"] + "]") if c.get("unit") else ""
        tol = cmp_symbol(c) + fmt(c.get("tolerance"))
        reason = c.get("tolerance_reason", "")
        h.append("<tr><td><code>%s</code></td><td>%s</td><td>%s%s</td><td>%s</td><td>%s</td><td title=\"%s\">%s</td>"
                 "<td class=\"%s\"><b>%s</b>%s</td>%s</tr>" % (
                     html.escape(c["id"]), html.escape(c.get("source", "")), html.escape(c.get("quantity", "")),
                     html.escape(unit), fmt(c.get("paper")), fmt(c.get("reproduced")), html.escape(reason, quote=True),
                     html.escape(tol), cls, html.escape(v),
                     "" if c.get("kind") == "paper" else " <small>(invariant)</small>",
                     ("<td>%s</td>" % html.escape(c.get("note", ""))) if full else ""))
    h.append("</table>")
    return "\n".join(h)


def htmlonly(s):
    return "\\htmlonly\n" + s + "\n\\endhtmlonly\n"


def summary(claims):
    hyp = ("forensics_", "recon_")
    paper = [c for c in claims if c.get("kind") == "paper" and not c["id"].startswith(hyp)]
    nhyp = len([c for c in claims if c["id"].startswith(hyp)])
    inv = [c for c in claims if c.get("kind") != "paper" and not c["id"].startswith(hyp)]
    rep = [c for c in paper if (c.get("verdict") or verdict(c)) == "reproduced"]
    inv_ok = [c for c in inv if (c.get("verdict") or verdict(c)) == "reproduced"]
    head = ("<p><b>%d</b> ledger rows: <b>%d</b> claims of the paper computed from the printed data, "
            "<b>%d</b> reproduced, <b>%d</b> not reproduced; <b>%d</b> invariants, <b>%d</b> hold; <b>%d</b> rows "
            "of forensics and of the reconstructed design (measured hypotheses, ids <code>forensics_*</code> and "
            "<code>recon_*</code>), on their own pages.</p>"
            % (len(claims), len(paper), len(rep), len(paper) - len(rep), len(inv), len(inv_ok), nhyp))
    return head + rows_table(paper, full=False)


def summary_md(claims):
    """The summary as a Markdown table (for the README): the paper's claims from the printed data."""
    hyp = ("forensics_", "recon_")
    rows = [c for c in claims if c.get("kind") == "paper" and not c["id"].startswith(hyp)]
    out = ["| id | source | quantity | paper | ours | verdict |", "|---|---|---|---|---|---|"]
    for c in rows:
        q = c.get("quantity", "").replace("|", "\\|")
        unit = (" [" + c["unit"] + "]") if c.get("unit") else ""
        out.append("| `%s` | %s | %s%s | %s | %s | %s |" % (c["id"], c.get("source", "").replace("|", "\\|"), q, unit,
                                                        fmt(c.get("paper")), fmt(c.get("reproduced")),
                                                        c.get("verdict") or verdict(c)))
    n_rep = sum(1 for c in rows if (c.get("verdict") or verdict(c)) == "reproduced")
    out.append("")
    out.append("%d claims computed from the printed data: %d reproduced, %d not reproduced "
               "(generated from build/ledger.json by docs/build_pages.py)." % (len(rows), n_rep, len(rows) - n_rep))
    return "\n".join(out) + "\n"


def figures(name, figdir):
    pat = re.compile(r"^" + re.escape(name) + r"([^0-9].*)?\.png$")
    files = sorted(f for f in (os.listdir(figdir) if os.path.isdir(figdir) else []) if pat.match(f))
    if not files:
        return htmlonly('<div class="%s" style="border:2px solid #c00;padding:1em;color:#c00">'
                        "Figure <code>%s</code> has not been generated (no %s/%s*.png).</div>"
                        % (MISSING_CLASS, html.escape(name), html.escape(os.path.basename(figdir)), html.escape(name)))
    out = []
    for f in files:
        out.append("\\image html %s \"%s\"\n" % (f, f[:-4]))
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pages", required=True)
    ap.add_argument("--ledger", required=True)
    ap.add_argument("--figures", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    try:
        with open(a.ledger) as fh:
            claims = json.load(fh)["claims"]
    except (OSError, ValueError, KeyError) as e:
        print("build_pages: cannot read the ledger %s: %s (run make check first)" % (a.ledger, e), file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "summary.md.txt"), "w") as fh:
        fh.write(summary_md(claims))
    for name in sorted(os.listdir(a.pages)):
        if not name.endswith(".md"):
            continue
        out = []
        with open(os.path.join(a.pages, name)) as fh:
            for line in fh:
                s = line.strip()
                m = re.fullmatch(r"@(\w+)(?::(.*))?@", s)
                if not m:
                    out.append(line)
                    continue
                key, arg = m.group(1), m.group(2)
                if key == "SUMMARY":
                    out.append(htmlonly(summary(claims)))
                elif key == "LEDGER_TABLE":
                    out.append(htmlonly(rows_table(claims)))
                elif key == "ROWS_SOURCE":
                    out.append(htmlonly(rows_table([c for c in claims if arg in c.get("source", "")])))
                elif key == "ROWS_ID":
                    out.append(htmlonly(rows_table([c for c in claims if c["id"].startswith(arg)])))
                elif key == "FIGURES":
                    out.append(figures(arg, a.figures))
                else:
                    print("build_pages: %s: unknown placeholder %s" % (name, s), file=sys.stderr)
                    return 2
        tmp = os.path.join(a.out, name + ".tmp")
        with open(tmp, "w") as fh:
            fh.write("".join(out))
        os.replace(tmp, os.path.join(a.out, name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
