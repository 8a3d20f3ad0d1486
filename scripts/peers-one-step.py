"""probsynth against Storm on the one-step PRISM exports (issue 13, point 3): the same
model (Storm's product equals the integer export's state for state), timed end to end in
one run, one process at a time.

For each scenario: probsynth `synth` (symbolic engine, default settings; and the explicit
engine), then Storm through stormpy on `export prism --encoding object|location`
(`--steps one`): the sparse engine (build, then sound value iteration) and the dd engine
(symbolic build with Sylvan, then value iteration). Times are wall-clock seconds of the
whole job (parse, build, check), each in its own process under a time limit. PRISM's own
engines are not run: PRISM is not installable on the machine this was written on (no
network route to its downloads); `export prism` writes the same files PRISM reads.

usage: python scripts/peers-one-step.py [SCENARIO.toml ...]   (from the repository root,
after `cargo build --release`; needs .venv with stormpy: `bash tests/run.sh` makes it)
"""

import json
import os
import subprocess
import sys
import tempfile
import time

BIN = "./target/release/probsynth"
PY = ".venv/bin/python"
LIMIT = int(os.environ.get("PEERS_LIMIT", "120"))

STORM = r"""
import json, sys, time, stormpy, stormpy.environments
t0 = time.time()
model_path, props_path, engine = sys.argv[1], sys.argv[2], sys.argv[3]
prog = stormpy.parse_prism_program(model_path)
if engine == "dd":
    prog = prog.substitute_formulas()
props = stormpy.parse_properties(open(props_path).read(), prog)
if engine == "dd":
    m = stormpy.build_symbolic_model(prog, props)
    r = stormpy.model_checking(m, props[0], only_initial_states=True)
    r.filter(stormpy.create_filter_initial_states(m))
    value = r.get_max()
else:
    m = stormpy.build_model(prog, props)
    env = stormpy.environments.sound()
    r = stormpy.model_checking(m, props[0], environment=env)
    value = r.get_value(m.initial_states[0])
print(json.dumps({"value": value, "states": m.nr_states, "s": time.time() - t0}))
"""


def timed(cmd):
    t0 = time.time()
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=LIMIT)
    except subprocess.TimeoutExpired:
        return None, "TO"
    dt = time.time() - t0
    if out.returncode != 0:
        return None, "ERR " + out.stderr.strip().splitlines()[-1][:60] if out.stderr.strip() else "ERR"
    try:
        return json.loads(out.stdout), dt
    except json.JSONDecodeError:
        # Storm writes warnings to stdout too; its report is the last line.
        return json.loads(out.stdout.strip().splitlines()[-1]), dt


def cell(r, dt):
    if r is None:
        return dt
    return f"{dt:.2f}s"


def main():
    scenarios = sys.argv[1:] or [
        f"specs/{n}.toml"
        for n in [
            "arch3",
            "blocks3",
            "blocks4",
            "blocks5",
            "blocks6",
            "compound5",
            "diagonal3",
            "temporal3",
            "guarded-tower6",
        ]
    ]
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"commit {rev}, limit {LIMIT} s per job, one job at a time\n")
    print("| scenario | MDP states | probsynth symbolic | probsynth explicit | Storm sparse object | Storm sparse location | Storm dd object | Storm dd location | Pmax (probsynth, sound) | Storm dd's value (plain VI) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as d:
        script = os.path.join(d, "storm_job.py")
        with open(script, "w") as f:
            f.write(STORM)
        for sc in scenarios:
            sym, t_sym = timed([BIN, "synth", sc, "--json", "--quiet"])
            exp, t_exp = timed([BIN, "synth", sc, "--engine", "explicit", "--json", "--quiet"])
            name = os.path.splitext(os.path.basename(sc))[0]
            cells, dd_value = [], "-"
            for engine in ["sparse", "dd"]:
                for enc in ["object", "location"]:
                    subprocess.run([BIN, "export", "prism", sc, "--encoding", enc, "-o", d], capture_output=True, check=True)
                    r, dt = timed([PY, script, os.path.join(d, f"{name}-{enc}.nm"), os.path.join(d, f"{name}.props"), engine])
                    cells.append(cell(r, dt))
                    if r is not None and engine == "sparse" and sym is not None:
                        # Storm's sparse engine is sound: it must agree.
                        assert abs(r["value"] - sym["pmax"]) < 1e-6, (name, enc, r, sym["pmax"])
                    if r is not None and engine == "dd":
                        dd_value = f"{r['value']:.9f}"
            pmax = f"{sym['pmax']:.9f}" if sym else "-"
            states = exp["mdp_states"] if exp else "-"
            print(f"| {name} | {states} | {cell(sym, t_sym)} | {cell(exp, t_exp)} | " + " | ".join(cells) + f" | {pmax} | {dd_value} |", flush=True)


if __name__ == "__main__":
    main()
