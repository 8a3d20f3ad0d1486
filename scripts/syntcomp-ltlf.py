#!/usr/bin/env python3
"""Translate the LTLf benchmarks of the synthesis competition's finite-trace track with
probsynth and with MONA (through ltlf2dfa), and tabulate per family how many finished
within the time limit and the median time where both finished (issue 15).

Input: the `tlsf-fin` folder of https://github.com/SYNTCOMP/benchmarks (checked out or
exported, e.g. `git archive HEAD tlsf-fin | tar -x -C DIR`). Each TLSF file becomes
`(assumptions) -> (guarantees)` in probsynth's syntax (SPEC 4, which ltlf2dfa's parser
reads too): `X[!]` is the strong next `X`, `&&` and `||` are `&` and `|`.

Every formula runs in its own process with a wall-clock limit (default 60 s), probsynth
first and MONA second, one at a time (no two runs share the 2 cores). Results go to a CSV
(one row per formula and tool) and a Markdown table on stdout.

    python3 scripts/syntcomp-ltlf.py DIR/tlsf-fin --probsynth target/release/probsynth \\
        --sample 30 --timeout 60 --csv docs/results/syntcomp-ltlf.csv

Needs `mona` on PATH and the `ltlf2dfa` package for the MONA column (`--no-mona` skips it).
"""

import argparse
import csv
import json
import os
import re
import statistics
import subprocess
import sys
import time

FAMILIES = [
    ("Random/Lydia", "Random/Lydia"),
    ("Random/Syft", "Random/Syft"),
    ("Patterns/GFand", "Patterns/GFand"),
    ("Patterns/Uright", "Patterns/Uright"),
    ("Single-Counter", "Two-player-Game/Single-Counter"),
    ("Double-Counter", "Two-player-Game/Double-Counter"),
    ("Nim", "Two-player-Game/Nim"),
]

RESERVED = {"X", "WX", "N", "F", "G", "U", "R", "W", "last", "true", "false"}


def block(text, name):
    """The body of `NAME { ... }` (braces balanced), or None."""
    m = re.search(r"\b" + name + r"\s*\{", text)
    if not m:
        return None
    depth, i = 1, m.end()
    while depth and i < len(text):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        i += 1
    return text[m.end() : i - 1]


def conjunction(body):
    parts = [p.strip() for p in body.split(";") if p.strip()] if body else []
    return " & ".join(f"({p})" for p in parts) if parts else "true"


def convert(text):
    """The TLSF specification as one LTLf formula in probsynth's syntax."""
    main = block(text, "MAIN") or text
    assume = block(main, "ASSUMPTIONS") or block(main, "ASSUME")
    guarantee = block(main, "GUARANTEES") or block(main, "GUARANTEE")
    g = conjunction(guarantee)
    f = f"({conjunction(assume)}) -> ({g})" if assume and assume.strip() else g
    f = f.replace("X[!]", "X ").replace("&&", "&").replace("||", "|")

    # Atoms that collide with operator words get a suffix.
    def rename(m):
        w = m.group(0)
        return w + "_" if w in RESERVED - {"X", "F", "G", "U", "R", "W", "true", "false"} else w

    return re.sub(r"\b[A-Za-z_][A-Za-z0-9_]*\b", rename, f)


def run(cmd, timeout, stdin=None):
    t0 = time.monotonic()
    try:
        p = subprocess.run(
            cmd, input=stdin, capture_output=True, text=True, timeout=timeout
        )
        return time.monotonic() - t0, p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        return time.monotonic() - t0, None, "", "timeout"


# MONA's own run is timed, not ltlf2dfa's Python around it (its guard simplification by
# sympy can take longer than MONA itself): the child writes ltlf2dfa's MONA program, runs
# `mona -q -u -w` on it as ltlf2dfa does, and counts the automaton's states but MONA's
# initial state 0, which ltlf2dfa drops too.
MONA_CHILD = r"""
import re, subprocess, sys, tempfile, time
from ltlf2dfa.base import MonaProgram
from ltlf2dfa.parser.ltlf import LTLfParser
limit = float(sys.argv[1])
f = LTLfParser()(sys.stdin.read())
with tempfile.NamedTemporaryFile("w", suffix=".mona", delete=False) as fh:
    fh.write(MonaProgram(f).mona_program())
t0 = time.monotonic()
try:
    out = subprocess.run(["mona", "-q", "-u", "-w", fh.name], capture_output=True,
                         text=True, timeout=limit).stdout
except subprocess.TimeoutExpired:
    print("TIMEOUT")
    sys.exit(0)
secs = time.monotonic() - t0
if "Formula is unsatisfiable" in out:
    states = {"1"}
else:
    states = set(re.findall(r"^State (\d+):", out, re.M)) - {"0"}
if not states:
    sys.exit("mona gave no automaton: " + out[-200:])
print("SECS", secs)
print("STATES", len(states))
"""


def probsynth(exe, formula, timeout):
    secs, rc, out, err = run(
        [exe, "dfa", "-f", formula, "--json", "--timeout", str(timeout)], timeout + 5
    )
    if rc == 0 and secs <= timeout:
        return "ok", secs, json.loads(out)["states"]
    if rc == 0:
        # `--timeout` bounds the translation; the whole run (output included) must also
        # end within the limit, as MONA's must.
        return "timeout", secs, None
    if rc is None or "--timeout" in err:
        return "timeout", secs, None
    return "error: " + err.strip().splitlines()[-1][:120] if err.strip() else "error", secs, None


def mona(formula, timeout):
    secs, rc, out, err = run(
        [sys.executable, "-c", MONA_CHILD, str(timeout)], timeout + 120, stdin=formula
    )
    m = re.search(r"^STATES (\d+)$", out, re.M)
    if rc == 0 and m:
        return "ok", float(re.search(r"^SECS (\S+)$", out, re.M).group(1)), int(m.group(1))
    if rc is None or "TIMEOUT" in out:
        return "timeout", timeout, None
    return "error: " + (err.strip().splitlines() or [""])[-1][:120], secs, None


def files(root, sub, sample):
    out = []
    for d, _, fs in os.walk(os.path.join(root, sub)):
        out += [os.path.join(d, f) for f in fs if f.endswith(".tlsf")]
    out.sort()
    if sample and len(out) > sample:
        step = len(out) / sample
        out = [out[int(i * step)] for i in range(sample)]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("root", help="the tlsf-fin folder")
    ap.add_argument("--probsynth", default="target/release/probsynth")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--sample", type=int, default=0, help="at most this many per family, evenly spaced")
    ap.add_argument("--csv", help="write one row per formula and tool")
    ap.add_argument("--no-mona", action="store_true")
    ap.add_argument("--families", help="comma-separated family names (default: all seven)")
    ap.add_argument("--table", metavar="CSV", help="tabulate an earlier run's CSV, run nothing")
    a = ap.parse_args()
    fams = FAMILIES
    if a.families:
        want = a.families.split(",")
        fams = [f for f in FAMILIES if f[0] in want]
    rows = []
    if a.table:
        rows = list(csv.DictReader(open(a.table)))
        for r in rows:
            r["seconds"] = float(r["seconds"])
        a.no_mona = not any(r["tool"] == "mona" for r in rows)
        fams = [f for f in fams if any(r["family"] == f[0] for r in rows)]
    for name, sub in ([] if a.table else fams):
        for path in files(a.root, sub, a.sample):
            formula = convert(open(path).read())
            rel = os.path.relpath(path, a.root)
            r = {"family": name, "file": rel}
            st, secs, n = probsynth(a.probsynth, formula, a.timeout)
            rows.append(dict(r, tool="probsynth", status=st, seconds=round(secs, 4), states=n))
            if not a.no_mona:
                st2, secs2, n2 = mona(formula, a.timeout)
                rows.append(dict(r, tool="mona", status=st2, seconds=round(secs2, 4), states=n2))
            print(f"{rel}: probsynth {st} {secs:.2f}s {n}"
                  + ("" if a.no_mona else f" | mona {st2} {secs2:.2f}s {n2}"), file=sys.stderr)
    if a.csv and not a.table:
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=["family", "file", "tool", "status", "seconds", "states"])
            w.writeheader()
            w.writerows(rows)
    tools = ["probsynth"] + ([] if a.no_mona else ["mona"])
    print(f"| family | formulas | " + " | ".join(f"{t} finished" for t in tools)
          + " | median s where both finished (" + " / ".join(tools) + ") | state counts |")
    print("|---" * (4 + len(tools)) + "|")
    for name, _ in fams:
        fr = [r for r in rows if r["family"] == name]
        by = {t: {r["file"]: r for r in fr if r["tool"] == t} for t in tools}
        n = len(by["probsynth"])
        done = {t: sum(1 for r in by[t].values() if r["status"] == "ok") for t in tools}
        both = [f for f in by["probsynth"] if all(by[t][f]["status"] == "ok" for t in tools)]
        med = " / ".join(
            f"{statistics.median(by[t][f]['seconds'] for f in both):.3f}" if both else "-"
            for t in tools
        )
        # MONA's DFA accepts the empty trace where the formula holds on it; probsynth's
        # never does (SPEC 4). That can add one state to probsynth's (a distinct rejecting
        # initial state) or to MONA's (an accepting initial state that is never re-entered,
        # as for a formula false on every non-empty trace but true on the empty one).
        agree = "-"
        if len(tools) == 2 and both:
            same = sum(
                1 for f in both
                if int(by["probsynth"][f]["states"]) - int(by["mona"][f]["states"]) in (-1, 0, 1)
            )
            agree = f"{same}/{len(both)} agree"
        print(f"| {name} | {n} | " + " | ".join(str(done[t]) for t in tools) + f" | {med} | {agree} |")


if __name__ == "__main__":
    main()
