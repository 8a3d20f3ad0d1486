#!/usr/bin/env python3
"""The reordering study of docs/RESULTS.md (issue 27): per scenario and encoding, the
default ordering, the best heuristic preset, sifting once from the default, `--reorder
auto` from the default, a poor ordering alone and with `--reorder auto`, and the exact
minimum over orders of whole meta-variables where it fits (at most 10 of them). Whole
`synth` runs, one process each, on this machine; `transition` is the relation's nodes as
the report counts them, `s` the run's seconds (reordering included).

usage: python3 scripts/reorder-study.py OUT.md SCENARIO.toml[:ENCODINGS] ...
       (from the repository root, after `cargo build --release`; ENCODINGS defaults to
       object,location; a scenario given as tower:N is generated with `gen tower`)
"""
import json
import os
import subprocess
import sys
import tempfile

BIN = "./target/release/probsynth"
TIMEOUT = int(os.environ.get("STUDY_TIMEOUT", "60"))
# The poor ordering: the (groups dfa, state, action; blocked; lsb first).
POOR = ["--groups", "dfa,state,action", "--interleave", "false", "--bits", "lsb"]


def synth(path, enc, *args):
    cmd = [BIN, "--quiet", "synth", path, "--encoding", enc, "--json",
           "--timeout", str(TIMEOUT), *args]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT + 30)
    except subprocess.TimeoutExpired:
        return "TO"
    if out.returncode != 0:
        err = out.stderr.strip().splitlines()
        if "takes at most" in out.stderr:
            return "n/a (over 10 meta-variables)"
        return "TO" if "time limit" in out.stderr else ("out of nodes" if "ran out" in out.stderr else (err[-1][:60] if err else "error"))
    return json.loads(out.stdout)


def cell(r):
    if isinstance(r, str):
        return r
    t = r["dd"]["transition"]
    s = r["times_s"]["total"]
    ro = r["dd"].get("reordering")
    extra = ""
    if ro:
        extra = f", {ro['reorderings']}x {ro['time_s']:.2f} s"
    return f"{t:,} / {s:.2f} s{extra}"


def best_preset(path, enc, tmp):
    d = os.path.join(tmp, f"sweep-{os.path.basename(path)}-{enc}")
    subprocess.run([BIN, "--quiet", "sweep", path, "--strategy", "heuristic", "--orderings",
                    "12", "--encoding", enc, "--timeout", str(TIMEOUT), "-o", d],
                   capture_output=True, text=True)
    try:
        recs = json.load(open(os.path.join(d, "sweep.json")))
    except (OSError, ValueError):
        return "error"
    ok = [r for r in recs if r.get("status") == "ok" and r.get("dd_transition")]
    if not ok:
        return "none finished"
    b = min(ok, key=lambda r: r["dd_transition"])
    return f"{b['dd_transition']:,} / {b['time_s']:.2f} s"


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, specs = sys.argv[1], sys.argv[2:]
    rows = ["| scenario | encoding | default | best preset | sift once | auto | poor | poor + auto | exact (meta-variables) |",
            "|---|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for spec in specs:
            path, _, encs = spec.partition(":")
            if path.startswith("tower") and path[5:].isdigit():
                n = path[5:]
                path = os.path.join(tmp, f"tower{n}.toml")
                subprocess.run([BIN, "gen", "tower", "--blocks", n, "-o", path], check=True,
                               capture_output=True)
            for enc in (encs or "object,location").split(","):
                name = os.path.basename(path).removesuffix(".toml")
                print(f"{name} {enc}", file=sys.stderr, flush=True)
                default = synth(path, enc)
                big = not isinstance(default, str) and default["dd"]["transition"] > 200_000
                cells = [
                    cell(default),
                    "-" if big else best_preset(path, enc, tmp),
                    "-" if big else cell(synth(path, enc, "--reorder", "once")),
                    cell(synth(path, enc, "--reorder", "auto")),
                    cell(synth(path, enc, *POOR)),
                    cell(synth(path, enc, *POOR, "--reorder", "auto")),
                    "-" if big else cell(synth(path, enc, "--reorder", "once", "--reorder-method", "exact")),
                ]
                rows.append(f"| {name} | {enc} | " + " | ".join(cells) + " |")
                print(rows[-1], file=sys.stderr, flush=True)
    with open(out, "w") as f:
        f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
