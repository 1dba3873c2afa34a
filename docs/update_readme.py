#!/usr/bin/env python3
"""Replaces the block between <!-- summary:begin --> and <!-- summary:end --> in README.md
with the generated summary table (build/docs/pages/summary.md.txt, written by build_pages.py).

Usage: update_readme.py --summary FILE --readme README.md [--check]
With --check, exits 1 (and changes nothing) if the README's block differs from the summary."""
import argparse
import sys

BEGIN, END = "<!-- summary:begin -->", "<!-- summary:end -->"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--summary", required=True)
    ap.add_argument("--readme", required=True)
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    try:
        summary = open(a.summary).read()
        text = open(a.readme).read()
    except OSError as e:
        print("update_readme: %s" % e, file=sys.stderr)
        return 2
    if BEGIN not in text or END not in text:
        print("update_readme: %s has no %s ... %s block" % (a.readme, BEGIN, END), file=sys.stderr)
        return 2
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    new = head + BEGIN + "\n" + summary + END + tail
    if a.check:
        if new != text:
            print("update_readme: the README summary is out of date; run `make readme`", file=sys.stderr)
            return 1
        return 0
    if new != text:
        tmp = a.readme + ".tmp"
        with open(tmp, "w") as fh:
            fh.write(new)
        import os
        os.replace(tmp, a.readme)
        print("update_readme: README.md summary updated")
    return 0


if __name__ == "__main__":
    sys.exit(main())
