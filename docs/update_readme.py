#!/usr/bin/env python3
"""Regenerates the two generated blocks of README.md:

- between <!-- headline:begin --> and <!-- headline:end -->: the three-line headline (the
  paper's headline numbers against ours, with their verdicts, and what to open first), made
  here from build/ledger.json (--ledger);
- between <!-- summary:begin --> and <!-- summary:end -->: the summary table
  (build/docs/pages/summary.md.txt, written by build_pages.py; --summary).

Nothing in either block is typed: every number and verdict is read from the ledger.

Usage: update_readme.py --readme README.md [--ledger build/ledger.json] [--summary FILE] [--check]
With --check, exits 1 (and changes nothing) if a block differs from what would be generated."""
import argparse
import json
import math
import os
import sys

SUMMARY = ("<!-- summary:begin -->", "<!-- summary:end -->")
HEADLINE = ("<!-- headline:begin -->", "<!-- headline:end -->")

# The headline quantities: (label, ledger ids shown side by side, label of each id or None).
# The first id of each entry carries the verdict shown in bold; further ids are the other
# reading of Fig. 3, shown beside it.
HEADLINE_ROWS = [
    ("ε_max of G_s", [("eps_max", None)]),
    ("Fig. 7 tracking error with the DOB", [("track_err_dob_nm", "(b)"), ("track_err_dob_inner_nm", "(a)")]),
    ("μ peak with the DOB (ωn ± 15 %, ζ ± 5 %)", [("mu_peak_upper", None)]),
    ("|S| peak with the DOB", [("s_peak_db", "(a)"), ("s_peak_db_classical", "(b)")]),
]

PASS_WORDS = ("reproduced", "holds", "hypothesis fits")


def sig(v, digits=3):
    """v to `digits` significant digits, without exponent for ordinary magnitudes."""
    if v is None or not math.isfinite(v):
        return "n/a"
    if v == 0:
        return "0"
    e = math.floor(math.log10(abs(v)))
    decimals = max(0, digits - 1 - e)
    if abs(e) >= 6:
        return "%.*g" % (digits, v)
    return "%.*f" % (decimals, v)


def plain(v):
    """The paper's value as printed: the shortest decimal that round-trips (0.626, 4, 1)."""
    return "%g" % v if v is not None else "n/a"


def paper_text(row):
    """The paper's statement in words from the row's comparison: '< 1', '0.626', 'about 4'."""
    p, unit, cmp, tol = row.get("paper"), row.get("unit", ""), row.get("comparison", "within"), row.get("tolerance")
    u = (" " + unit) if unit else ""
    if cmp == "at_most":
        return "< %s%s" % (plain(p), u)
    if cmp == "at_least":
        return "> %s%s" % (plain(p), u)
    # a tolerance of 10 % or more of the value is the paper's "about" (half a unit of a
    # one-digit number); a smaller one is half a unit of the last printed digit
    if p and tol is not None and tol >= 0.1 * abs(p):
        return "about %s%s" % (plain(p), u)
    return plain(p) + u


def headline(ledger):
    rows = {r["id"]: r for r in ledger["claims"]}
    parts = []
    for label, ids in HEADLINE_ROWS:
        missing = [i for i, _ in ids if i not in rows]
        if missing:
            raise KeyError("headline: ledger has no row %s" % ", ".join(missing))
        first = rows[ids[0][0]]
        unit = first.get("unit", "")
        ours = []
        for i, tag in ids:
            r = rows[i]
            ours.append("%s%s%s" % (sig(r.get("reproduced")), (" " + unit) if unit else "", (" " + tag) if tag else ""))
        verdicts = sorted({rows[i]["verdict"] for i, _ in ids})
        parts.append("%s **%s** against the paper's %s: %s" % (label, ", ".join(ours), paper_text(first), " / ".join(verdicts)))
    line1 = "- **Paper against ours.** " + "; ".join(parts) + " (ledger `" + "`, `".join(
        i for _, ids in HEADLINE_ROWS for i, _ in ids) + "`; (a), (b): the two readings of Fig. 3)."
    # as the summary table: only rows of kind "paper" are the paper's claims; forensics
    # (measured hypotheses), the reconstructed design (ours), inputs and the calibration are not
    paper = [r for r in ledger["claims"] if r.get("kind", "paper") == "paper"]
    inv = [r for r in ledger["claims"] if r.get("kind") == "invariant"]
    n_rep = sum(1 for r in paper if r["verdict"] in PASS_WORDS)
    n_inv = sum(1 for r in inv if r["verdict"] in PASS_WORDS)
    line2 = ("- **In all.** %d of the paper's %d checkable claims reproduce from its printed data, %d do not; "
             "%d of %d invariants of our own computation hold (Riccati residuals, achieved norm ≤ γ, independent "
             "routes agreeing)." % (n_rep, len(paper), len(paper) - n_rep, n_inv, len(inv)))
    line3 = ("- **Open first:** `build/docs/html/index.html` (written by `make docs`, also by `make test`): the "
             "walkthrough, figure by figure, with every ledger row; the whole ledger is `build/ledger.md`.")
    return "\n".join([line1, line2, line3]) + "\n"


def replace_block(text, markers, body, readme):
    begin, end = markers
    if begin not in text or end not in text:
        raise ValueError("%s has no %s ... %s block" % (readme, begin, end))
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + body + end + tail


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--summary")
    ap.add_argument("--ledger")
    ap.add_argument("--readme", required=True)
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    if not a.summary and not a.ledger:
        print("update_readme: nothing to do (give --summary and/or --ledger)", file=sys.stderr)
        return 2
    try:
        text = open(a.readme).read()
        new = text
        if a.ledger:
            new = replace_block(new, HEADLINE, headline(json.load(open(a.ledger))), a.readme)
        if a.summary:
            new = replace_block(new, SUMMARY, open(a.summary).read(), a.readme)
    except (OSError, ValueError, KeyError) as e:
        print("update_readme: %s" % e, file=sys.stderr)
        return 2
    if a.check:
        if new != text:
            print("update_readme: the README's generated blocks (headline, summary) are out of date; run `make readme`",
                  file=sys.stderr)
            return 1
        return 0
    if new != text:
        tmp = a.readme + ".tmp"
        with open(tmp, "w") as fh:
            fh.write(new)
        os.replace(tmp, a.readme)
        print("update_readme: README.md updated")
    return 0


if __name__ == "__main__":
    sys.exit(main())
