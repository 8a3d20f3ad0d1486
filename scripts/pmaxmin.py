"""Pmaxmin_K against K (issue 14): for every bundled scenario and the hand-computed
`specs/games/handoff.toml`, `probsynth compare --json` (probabilistic Pmax, the stochastic
game's Pmaxmin_1..3 on the explicit arena, the reactive game with one intervention), with
and without adversarial failures. Prints the Markdown table of docs/RESULTS.md and writes
the plot `docs/results/pmaxmin.svg` (one line per scenario, lower bounds; hand-written SVG,
no plotting library needed).

usage: python scripts/pmaxmin.py   (from the repository root, after `cargo build --release`)
"""

import json
import os
import subprocess
import sys
from pathlib import Path

BIN = os.environ.get("PROBSYNTH", "./target/release/probsynth")


def compare(path, failures):
    args = [BIN, "compare", str(path), "--json", "--quiet"]
    if failures:
        args.append("--adversarial-failures")
    out = subprocess.run(args, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main():
    paths = sorted(Path("specs").glob("*.toml")) + [Path("specs/games/handoff.toml")]
    rows = []
    print("| scenario | failures | Pmax = Pmaxmin_0 | Pmaxmin_1 | Pmaxmin_2 | Pmaxmin_3 | reactive, K = 1 |")
    print("|---|---|---|---|---|---|---|")
    for p in paths:
        for failures in (False, True):
            r = compare(p, failures)
            vals = [r["pmax"]] + [g["bounds"][0] for g in r["pmaxmin"]]
            rows.append((r["scenario"] + (" (failures)" if failures else ""), vals))
            cells = " | ".join(f"{v:.6f}" for v in vals)
            real = "realizable" if r["realizable"] else "not realizable"
            print(f"| {r['scenario']} | {'yes' if failures else 'no'} | {cells} | {real} |")
            sys.stdout.flush()
    svg(rows, Path("docs/results/pmaxmin.svg"))


def svg(rows, path):
    # Scenarios with the same line are drawn once, named together.
    lines = {}
    for name, vals in rows:
        key = tuple(round(v, 6) for v in vals)
        lines.setdefault(key, []).append(name)
    w, h, left, top, pw, ph = 760, 420, 60, 30, 420, 330
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"]
    x = lambda k: left + pw * k / 3
    y = lambda v: top + ph * (1 - v)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{left}" y="18" font-size="14">Pmaxmin_K against K (lower bounds; K = 0 is Pmax)</text>']
    for k in range(4):
        out.append(f'<line x1="{x(k)}" y1="{top}" x2="{x(k)}" y2="{top + ph}" stroke="#ddd"/>')
        out.append(f'<text x="{x(k)}" y="{top + ph + 16}" text-anchor="middle">K = {k}</text>')
    for v in (0, 0.25, 0.5, 0.75, 1):
        out.append(f'<line x1="{left}" y1="{y(v)}" x2="{left + pw}" y2="{y(v)}" stroke="#ddd"/>')
        out.append(f'<text x="{left - 6}" y="{y(v) + 4}" text-anchor="end">{v:g}</text>')
    ly = top
    for i, (vals, names) in enumerate(sorted(lines.items(), key=lambda kv: -sum(kv[0]))):
        c = colors[i % len(colors)]
        pts = " ".join(f"{x(k):.1f},{y(v):.1f}" for k, v in enumerate(vals))
        out.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="2"/>')
        for k, v in enumerate(vals):
            out.append(f'<circle cx="{x(k):.1f}" cy="{y(v):.1f}" r="3" fill="{c}"/>')
        # The legend: the names, wrapped at about 40 characters.
        chunks, cur = [], ""
        for nm in names:
            if cur and len(cur) + len(nm) > 40:
                chunks.append(cur + ",")
                cur = nm
            else:
                cur = f"{cur}, {nm}" if cur else nm
        chunks.append(cur)
        out.append(f'<rect x="{left + pw + 20}" y="{ly}" width="12" height="3" fill="{c}"/>')
        for j, t in enumerate(chunks):
            out.append(f'<text x="{left + pw + 38}" y="{ly + 5 + 13 * j}" font-size="10">{t}</text>')
        ly += 13 * len(chunks) + 8
    out.append("</svg>")
    path.write_text("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
