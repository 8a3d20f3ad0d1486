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
TIMEOUT = 120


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


def cell(r, mem=False):
    if r is None:
        return "TO/err"
    t = f"{r['times_s']['total']:.3f}"
    if mem and r.get("peak_rss_bytes"):
        t += f" / {r['peak_rss_bytes'] / 2**20:.0f} MB"
    return t


def main():
    out_path = sys.argv[1] if len(sys.argv) > 1 else "docs/results/quantitative.md"
    tmp = tempfile.mkdtemp(prefix="probsynth-quant-")
    gen = []
    for fam, n in [("temporal", 4), ("guarded-pyramid", 6), ("temporal", 5)]:
        p = f"{tmp}/{fam}{n}.toml"
        subprocess.run([BIN, "gen", fam, "--blocks", str(n), "-o", p], check=True, capture_output=True)
        gen.append((f"{fam}{n}", p))
    scen = [(n, f"specs/{n}.toml") for n in ["temporal3", "compound5", "guarded-tower6"]] + gen
    lines = []
    lines.append(f"Commit {subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], capture_output=True, text=True).stdout.strip()}; seconds of whole `synth` runs (default settings: sound, epsilon 1e-6); TO/err: over {TIMEOUT} s or refused.\n")
    lines.append("| scenario | product states | exact or reference Pmax | explicit | explicit --plain (Pmax) | object sparse | object hybrid | location sparse | location hybrid | occupancy sparse | occupancy hybrid | object add | location add | Storm check only (sound) |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, path in scen:
        # temporal5: the concrete model (6.4 M product states) only under `location` with
        # the hybrid solver; the explicit engine and the sparse solver need over 8 GB.
        big = name == "temporal5"
        no_add = name in ("temporal4", "temporal5", "guarded-pyramid6")
        ex = synth(path, "--engine", "explicit") if not big else None
        plain = synth(path, "--engine", "explicit", "--plain") if not big else None
        cols = []
        for enc in ["object", "location", "occupancy"]:
            for solver in ["sparse", "hybrid"]:
                skip = big and (enc == "object" or (enc == "location" and solver == "sparse"))
                # Jacobi sweeps do not suit the slowly mixing tower (tens of thousands).
                skip = skip or (name == "guarded-tower6" and solver == "hybrid")
                cols.append(None if skip else synth(path, "--encoding", enc, "--solver", solver))
        adds = [None, None] if no_add else [synth(path, "--encoding", "object", "--solver", "add"), synth(path, "--encoding", "location", "--solver", "add")]
        st = storm(path, name, tmp) if not big else None
        ref = next((r for r in [ex] + cols if r is not None), None)
        states = ref["product_states"] if ref else "-"
        refv = f"{ref['pmax']:.9f} [{ref['pmax_bounds'][0]:.9f}, {ref['pmax_bounds'][1]:.9f}]" if ref else "-"
        plain_s = f"{plain['times_s']['total']:.3f} ({plain['pmax']:.7f})" if plain else "-"
        st_s = f"{st['check_s']:.3f} ({st['value']:.7f})" if st else "-"
        skipped = lambda i: (big and i < 3) or (name == "guarded-tower6" and i % 2 == 1)
        lines.append(f"| {name} | {states} | {refv} | {cell(ex) if not big else '-'} | {plain_s} | " + " | ".join('-' if skipped(i) else cell(c, big or name == 'temporal4') for i, c in enumerate(cols)) + " | " + " | ".join('-' if no_add else cell(a) for a in adds) + f" | {st_s} |")
        sys.stderr.write(lines[-1] + "\n")
    lines.append("")
    lines.append("Sound methods, explicit engine (solve phase only; sweeps summed over blocks):\n")
    lines.append("| scenario | auto | optimistic | interval | policy | auto, no topological order |")
    lines.append("|---|---|---|---|---|---|")
    for name, path in scen[:5]:  # not temporal5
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
