#!/usr/bin/env python3
"""Figures of the quantitative-synthesis section of docs/RESULTS.md: whole `synth` runs of
probsynth (both engines, every solver and sound method) and Storm's sparse engine with its
sound settings on `export explicit` of the same product, in the same run, on this machine.

usage: python3 scripts/quantitative.py [OUT.md]   (from the repository root, after
`cargo build --release` and `bash tests/run.sh`, which installs Storm in .venv)
"""
import json
import os
import subprocess
import sys
import tempfile

BIN = "./target/release/probsynth"
PY = os.environ.get("PROBSYNTH_PYTHON", ".venv/bin/python")
TIMEOUT = 300


def synth(path, *args):
    cmd = [BIN, "--quiet", "synth", path, "--json", "--timeout", str(TIMEOUT), *args]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT + 30)
    except subprocess.TimeoutExpired:
        return None
    if out.returncode != 0:
        return None
    return json.loads(out.stdout)


def storm(path, name, tmp):
    subprocess.run([BIN, "--quiet", "export", "explicit", path, "-o", tmp], check=True, capture_output=True)
    out = subprocess.run([PY, "tests/storm/check_explicit.py", f"{tmp}/{name}.storm.tra", f"{tmp}/{name}.storm.lab", "1e-6"], capture_output=True, text=True)
    return json.loads(out.stdout) if out.returncode == 0 else None


def cell(r):
    if r is None:
        return "TO/err"
    return f"{r['times_s']['total']:.3f}"


def main():
    out_path = sys.argv[1] if len(sys.argv) > 1 else "docs/results/quantitative.md"
    tmp = tempfile.mkdtemp(prefix="probsynth-quant-")
    gen = []
    for fam, n in [("temporal", 4), ("guarded-pyramid", 6)]:
        p = f"{tmp}/{fam}{n}.toml"
        subprocess.run([BIN, "gen", fam, "--blocks", str(n), "-o", p], check=True, capture_output=True)
        gen.append((f"{fam}{n}", p))
    scen = [(n, f"specs/{n}.toml") for n in ["temporal3", "compound5", "guarded-tower6"]] + gen
    lines = []
    lines.append(f"Commit {subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], capture_output=True, text=True).stdout.strip()}; seconds of whole `synth` runs (default settings: sound, epsilon 1e-6); TO/err: over {TIMEOUT} s or refused.\n")
    lines.append("| scenario | product states | exact or reference Pmax | explicit | explicit --plain (Pmax) | object sparse | location sparse | occupancy sparse | object add | location add | Storm check only (sound) |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, path in scen:
        big = name == "temporal5"
        ex = synth(path, "--engine", "explicit") if not big else None
        plain = synth(path, "--engine", "explicit", "--plain") if not big else None
        cols = []
        for enc in ["object", "location", "occupancy"]:
            cols.append(synth(path, "--encoding", enc))
        adds = [None, None] if name in ("temporal4", "temporal5", "guarded-pyramid6") else [synth(path, "--encoding", "object", "--solver", "add"), synth(path, "--encoding", "location", "--solver", "add")]
        st = storm(path, name, tmp) if not big else None
        ref = next((r for r in [ex] + cols if r is not None), None)
        states = ref["product_states"] if ref else "-"
        refv = f"{ref['pmax']:.9f} [{ref['pmax_bounds'][0]:.9f}, {ref['pmax_bounds'][1]:.9f}]" if ref else "-"
        plain_s = f"{plain['times_s']['total']:.3f} ({plain['pmax']:.7f})" if plain else "-"
        st_s = f"{st['check_s']:.3f} ({st['value']:.7f})" if st else "-"
        lines.append(f"| {name} | {states} | {refv} | {cell(ex) if not big else '-'} | {plain_s} | " + " | ".join(cell(c) for c in cols) + " | " + " | ".join(cell(a) if not (name in ('temporal4', 'temporal5', 'guarded-pyramid6')) else '-' for a in adds) + f" | {st_s} |")
        sys.stderr.write(lines[-1] + "\n")
    lines.append("")
    lines.append("Sound methods, explicit engine (solve phase only; sweeps summed over blocks):\n")
    lines.append("| scenario | auto | optimistic | interval | policy | auto, no topological order |")
    lines.append("|---|---|---|---|---|---|")
    for name, path in scen[:5]:
        row = []
        for args in [["--sound-method", "auto"], ["--sound-method", "optimistic"], ["--sound-method", "interval"], ["--sound-method", "policy"], ["--no-topological"]]:
            r = synth(path, "--engine", "explicit", *args)
            row.append("TO/err" if r is None else f"{r['times_s']['solve']:.3f} s, {r['iterations']} sweeps")
        lines.append(f"| {name} | " + " | ".join(row) + " |")
        sys.stderr.write(lines[-1] + "\n")
    os.makedirs(os.path.dirname(out_path), exist_ok=True)
    with open(out_path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
