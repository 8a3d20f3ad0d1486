#!/usr/bin/env python3
"""probsynth and Storm's sparse engine side by side on the same product (issue 26, point 6).

For every task: whole `synth` runs of probsynth (the default `--encoding auto`, `object`,
`location`, `--engine explicit`; sound, epsilon 1e-6 absolute), then probsynth's own
`export explicit` of the product checked by Storm through stormpy with its sound settings
at the same absolute precision: the sound default (`topological`) and the other sound
min-max methods, of which the fastest is reported too. Storm's time is its model-checking
call alone (no parsing); probsynth's is the whole run. One process per run, one run after
the other: run it alone on the machine.

usage: python3 scripts/storm-side-by-side.py OUT.md [TASK ...]
       (from the repository root, after `cargo build --release` and `bash tests/run.sh`,
       which installs stormpy into .venv; TASK names limit the rows, e.g. temporal4)
env:   SIDE_TIMEOUT (seconds per probsynth run and per export, default 300),
       STORM_TIMEOUT (seconds per Storm method, default 60)

Storm is not run on a family's larger members once every sound method timed out on a
smaller one (the guarded towers from 9 blocks: Storm's sound methods pass a minute at 8).
"""
import json
import os
import subprocess
import sys
import tempfile
import time

BIN = "./target/release/probsynth"
PY = os.environ.get("PROBSYNTH_PYTHON", ".venv/bin/python")
TIMEOUT = float(os.environ.get("SIDE_TIMEOUT", "300"))
STORM_TIMEOUT = float(os.environ.get("STORM_TIMEOUT", "60"))
EPSILON = "1e-6"
STORM_SOUND = ["topological", "interval-iteration", "sound-value-iteration", "optimistic-value-iteration"]
TABLE_I = ["arch3", "blocks3", "blocks4", "blocks5", "blocks6", "compound5", "diagonal3", "temporal3", "guarded-tower6"]


def tasks(tmp):
    """(name, scenario file, what it is) in the order of the table."""
    out = [(n, f"specs/{n}.toml", "Table I") for n in TABLE_I]
    for fam, n, why in [("temporal", 4, "temporal"), ("temporal", 5, "temporal"),
                        ("guarded-tower", 7, "guarded tower"), ("guarded-tower", 8, "guarded tower, slowly mixing"),
                        ("guarded-tower", 9, "guarded tower, slowly mixing"), ("guarded-tower", 10, "guarded tower, slowly mixing")]:
        p = f"{tmp}/{fam}{n}.toml"
        subprocess.run([BIN, "gen", fam, "--blocks", str(n), "-o", p], check=True, capture_output=True)
        out.append((f"{fam}{n}", p, why))
    return out


def run(cmd, timeout=TIMEOUT):
    t0 = time.perf_counter()
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, time.perf_counter() - t0
    return out, time.perf_counter() - t0


def synth(path, *args):
    out, _ = run([BIN, "--quiet", "synth", path, "--json", "--epsilon", EPSILON, "--timeout", str(TIMEOUT), *args], TIMEOUT + 30)
    if out is None or out.returncode != 0:
        return None
    return json.loads(out.stdout)


def storm(path, name, tmp):
    """Storm's results per method, or a reason (str) when the export did not finish."""
    d = f"{tmp}/{name}"
    out, secs = run([BIN, "--quiet", "export", "explicit", path, "-o", d])
    if out is None or out.returncode != 0:
        return f"export over {TIMEOUT:.0f} s" if out is None else "export failed"
    res = {}
    for m in STORM_SOUND:
        out, _ = run([PY, "tests/storm/check_explicit.py", f"{d}/{name}.storm.tra", f"{d}/{name}.storm.lab", EPSILON, "--absolute", "--method", m], STORM_TIMEOUT)
        res[m] = json.loads(out.stdout) if out is not None and out.returncode == 0 else None
    subprocess.run(["rm", "-rf", d])
    return res


def t(r):
    return f"{r['times_s']['total']:.3f}" if r else "TO"


def main():
    out_path = sys.argv[1] if len(sys.argv) > 1 else "docs/results/storm-side-by-side.md"
    only = set(sys.argv[2:])
    tmp = tempfile.mkdtemp(prefix="probsynth-storm-")
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    lines = [
        f"Commit {commit}, {time.strftime('%Y-%m-%d')}; seconds; probsynth: whole `synth` runs (sound, `--epsilon {EPSILON}`); "
        f"Storm {{storm}}: the model-checking call alone on probsynth's `export explicit`, sound, absolute precision {EPSILON}; "
        f"TO: over {TIMEOUT:.0f} s (Storm: over {STORM_TIMEOUT:.0f} s, each method, parsing the export included). Ratios: probsynth's time over Storm's sound default (`topological`), and over Storm's fastest sound method.\n",
        "| task | product states | default (`auto`) | `object` | `location` | explicit | Storm `topological` | Storm fastest sound | `object` / Storm | `location` / Storm | `object` / fastest | `location` / fastest |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    version = "?"
    gave_up = set()  # families on which every Storm method timed out
    for name, path, _why in tasks(tmp):
        if only and name not in only:
            continue
        auto = synth(path)
        obj = synth(path, "--encoding", "object")
        loc = synth(path, "--encoding", "location")
        ex = synth(path, "--engine", "explicit")
        family = name.rstrip("0123456789")
        st = f"not run (over {STORM_TIMEOUT:.0f} s at a smaller size)" if family in gave_up else storm(path, name, tmp)
        if isinstance(st, dict) and not any(st.values()):
            gave_up.add(family)
        ref = next((r for r in [ex, obj, loc] if r), None)
        states = f"{ref['product_states']:,}" if ref else "-"
        auto_s = f"{t(auto)} (`{auto['encoding']}`)" if auto else "TO"
        if isinstance(st, str):
            sd, fast, fast_s = None, None, st
        else:
            ok = {m: r for m, r in st.items() if r}
            version = next((r["storm"] for r in ok.values()), version)
            sd = ok.get("topological")
            fm = min(ok, key=lambda m: ok[m]["check_s"]) if ok else None
            fast = ok[fm] if fm else None
            fast_s = f"{fast['check_s']:.3f} ({fm})" if fast else "TO"
        sd_s = f"{sd['check_s']:.3f}" if sd else ("-" if isinstance(st, str) else "TO")

        def ratio(r, s):
            return f"{r['times_s']['total'] / s['check_s']:.2f}" if r and s else "-"

        lines.append(f"| {name} | {states} | {auto_s} | {t(obj)} | {t(loc)} | {t(ex)} | {sd_s} | {fast_s} | "
                     f"{ratio(obj, sd)} | {ratio(loc, sd)} | {ratio(obj, fast)} | {ratio(loc, fast)} |")
        sys.stderr.write(lines[-1] + "\n")
    lines[0] = lines[0].replace("{storm}", version)
    os.makedirs(os.path.dirname(out_path) or ".", exist_ok=True)
    with open(out_path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
