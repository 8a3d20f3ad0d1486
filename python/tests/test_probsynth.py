"""The Python package against independent answers: values argued by hand in the scenario
headers, and the command line (``python -m probsynth ... --json``) on the same inputs."""

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import probsynth as ps

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"
# temporal3's header argues Pmax = 0.375^3 exactly.
TEMPORAL3 = 0.052734375


def cli(*args: str) -> dict:
    """The command line's JSON answer (the same library through clap and `report`)."""
    out = subprocess.run(
        [sys.executable, "-m", "probsynth", *args, "--json", "--quiet"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def same_report(py: dict, cl: dict) -> None:
    """Two reports of the same run: equal but for the measurements."""
    for d in (py, cl):
        d.pop("times_s", None)
        d.pop("peak_rss_bytes", None)
    assert py == cl


@pytest.fixture
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


# --- scenarios -------------------------------------------------------------------------


def test_load_and_properties():
    sc = ps.load(SPECS / "blocks3.toml")
    assert sc.name == "blocks3"
    assert sc.path == str(SPECS / "blocks3.toml")
    assert sc.objects == ["b1", "b2", "b3"]
    assert "else" in sc.locations and "gripper" in sc.locations
    assert sc.initial_state.count("=") == 3
    assert "blocks3" in repr(sc)
    assert sc.task.startswith("F")


def test_from_toml_and_its_errors_carry_the_line():
    text = (SPECS / "blocks3.toml").read_text()
    sc = ps.from_toml(text, "mine")
    assert sc.path is None and sc.objects == ["b1", "b2", "b3"]
    bad = text.replace('success = 0.9', 'success = 1.5', 1)
    assert bad != text
    with pytest.raises(ps.UserError) as e:
        ps.from_toml(bad, "bad")
    assert e.value.kind == "user" and e.value.exit_code == 1
    assert re.search(r"bad:\d+: .*success", str(e.value)), str(e.value)


def test_load_names_a_missing_file():
    with pytest.raises(ps.UserError) as e:
        ps.load("no/such/file.toml")
    assert "no/such/file.toml" in str(e.value)
    assert isinstance(e.value, ps.ProbsynthError)


def test_generate_matches_the_cli_and_rejects_nonsense():
    text = ps.generate("tower", 3)
    out = subprocess.run(
        [sys.executable, "-m", "probsynth", "gen", "tower", "-n", "3"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert text == out.stdout
    assert ps.from_toml(text).objects == ["b1", "b2", "b3"]
    with pytest.raises(ps.UserError):
        ps.generate("no-such-family", 3)
    with pytest.raises(TypeError):
        ps.generate("tower", 3, colour="red")


# --- dfa, explore ----------------------------------------------------------------------


def test_dfa_of_two_eventualities():
    # F a & F b: nothing seen, a seen, b seen, both seen; only the last accepts.
    d = ps.dfa("F a & F b")
    assert d.states == 4 and len(d.accepting) == 1 and sorted(d.atoms) == ["a", "b"]
    assert d.to_dict()["states"] == 4
    with pytest.raises(ps.UserError) as e:
        ps.dfa("F (a &")
    assert e.value.kind == "user"


def test_dfa_of_a_scenario_equals_the_cli():
    sc = ps.load(SPECS / "temporal3.toml")
    d = ps.dfa(sc).to_dict()
    c = cli("dfa", str(SPECS / "temporal3.toml"))
    for k in ("time_s", "output_s"):
        d.pop(k), c.pop(k)
    assert d == c
    assert d["states"] >= 4


def test_explore_equals_the_cli_and_stops_at_limits():
    sc = ps.load(SPECS / "blocks4.toml")
    e = ps.explore(sc).to_dict()
    c = cli("explore", str(SPECS / "blocks4.toml"))
    e.pop("time_s"), c.pop("time_s")
    assert e == c
    with pytest.raises(ps.LimitError) as err:
        ps.explore(sc, max_states=10)
    assert err.value.limit == "--max-states" and err.value.exit_code == 2


# --- synth -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"engine": "explicit"},
        {"encoding": "location", "solver": "hybrid"},
        {"encoding": "object", "solver": "add"},
        {"encoding": "integer"},
        {"encoding": "location", "relation": "monolithic", "sound_method": "interval"},
        {"groups": ["state", "dfa", "action"], "interleave": False, "bits": "lsb"},
        {"state_order": ["human", "b3", "b2", "b1"]},
        {"no_topological": True, "epsilon": 1e-8},
    ],
)
def test_synth_contains_the_exact_value_and_equals_the_cli(options):
    sc = ps.load(SPECS / "temporal3.toml")
    r = ps.synth(sc, **options)
    lo, hi = r.report.pmax_bounds
    assert lo <= TEMPORAL3 <= hi, (lo, hi)
    assert hi - lo <= 2 * options.get("epsilon", 1e-6)
    flags = []
    for k, v in options.items():
        flag = "--" + k.replace("_", "-")
        if v is True:
            flags.append(flag)
        elif isinstance(v, list):
            flags += [flag, ",".join(v)]
        else:
            flags += [flag, str(v).lower() if isinstance(v, bool) else str(v)]
    same_report(r.report.to_dict(), cli("synth", str(SPECS / "temporal3.toml"), *flags))
    assert r.policy is not None and abs(r.policy.pmax - r.report.pmax) < 1e-12


def test_synth_with_an_ordering_file_and_plain_answers():
    sc = ps.load(SPECS / "blocks4.toml")
    files = sorted((ROOT / "encodings").glob("*.toml"))
    assert files
    r = ps.synth(sc, ordering=str(files[0]))
    assert r.report.ordering is not None
    p = ps.synth(ps.load(SPECS / "temporal3.toml"), plain=True)
    assert p.report.pmax_bounds is None
    assert abs(p.report.pmax - TEMPORAL3) < 1e-4


def test_synth_bounded_and_reactive():
    sc = ps.load(SPECS / "temporal3.toml")
    b = ps.synth(sc, horizon=3)
    assert b.policy is None and b.report.horizon == 3
    # Three blocks each need a place: nothing succeeds in three steps from the start
    # (every block needs a pick and a place, and one is in the gripper at most).
    assert b.report.pmax == 0.0
    g = ps.synth(ps.load(SPECS / "blocks3.toml"), human="adversarial", max_interventions=1)
    c = cli("synth", str(SPECS / "blocks3.toml"), "--human", "adversarial")
    assert g.report.realizable == c["realizable"]
    assert g.report.winning_states == c["winning_states"]
    h = SPECS / "games" / "handoff.toml"
    s = ps.synth(ps.load(h), engine="explicit", human="stochastic-adversarial",
                 max_interventions=1, adversarial_failures=True)
    lo, hi = s.report.pmax_bounds
    assert lo <= 27 / 77 <= hi  # derived in the scenario's header
    c = cli("synth", str(h), "--engine", "explicit", "--human", "stochastic-adversarial",
            "--max-interventions", "1", "--adversarial-failures")
    assert c["pmax_bounds"] == [lo, hi]
    y = ps.synth(ps.load(h), human="stochastic-adversarial", max_interventions=1,
                 adversarial_failures=True)  # the symbolic engine
    ylo, yhi = y.report.pmax_bounds
    assert ylo <= 27 / 77 <= yhi and y.report.engine == "symbolic"


def test_synth_errors_are_typed():
    sc = ps.load(SPECS / "blocks4.toml")
    with pytest.raises(TypeError) as e:
        ps.synth(sc, encodng="object")
    assert "encodng" in str(e.value) and "encoding" in str(e.value)
    with pytest.raises(ps.UserError) as e:
        ps.synth(sc, encoding="nope")
    assert "nope" in str(e.value) and "--help" not in str(e.value)
    with pytest.raises(ps.UserError):
        ps.synth(sc, epsilon=2.0)
    with pytest.raises(ps.LimitError) as e:
        ps.synth(sc, max_nodes=10)  # the DFA construction's diagrams pass it first
    assert (e.value.limit, e.value.phase, e.value.kind) == ("--max-nodes", "dfa", "limit")
    with pytest.raises(ps.LimitError) as e:
        ps.synth(sc, max_nodes=200)
    assert (e.value.limit, e.value.phase, e.value.kind) == ("--max-nodes", "build", "limit")
    with pytest.raises(ps.LimitError) as e:
        ps.synth(ps.load(SPECS / "temporal3.toml"), plain=True, max_iterations=1)
    assert e.value.limit == "--max-iterations"


@pytest.mark.parametrize("engine", ["explicit", "symbolic"])
def test_a_call_past_its_memory_limit_raises_a_limit_error(engine):
    # The wait for the call reads the resident memory every 50 ms: a limit below what the
    # interpreter holds already ends the call at its engine's next check (arches7 takes
    # about a second), as the command line's watchdog ends a run.
    sc = ps.from_toml(ps.generate("arches", 7), "arches7")
    with pytest.raises(ps.LimitError) as e:
        ps.synth(sc, engine=engine, encoding=None if engine == "explicit" else "object", max_memory="1M")
    assert (e.value.limit, e.value.kind, e.value.exit_code) == ("--max-memory", "limit", 2)
    assert e.value.phase and "MiB passed 1.0 MiB" in str(e.value)
    # The same call within the default limit answers.
    assert ps.synth(ps.load(SPECS / "blocks3.toml"), engine=engine).report.pmax == 1.0


# --- policies --------------------------------------------------------------------------


@pytest.mark.parametrize("engine", ["symbolic", "explicit"])
def test_policy_answers_like_the_cli(engine):
    path = str(SPECS / "temporal3.toml")
    sc = ps.load(path)
    pol = ps.synth(sc, engine=engine).policy
    a = pol.action(sc.initial_state)
    c = cli("policy", path, "--state", sc.initial_state, "--engine", engine)
    assert a.action == c["action"] and abs(a.value - c["value"]) < 1e-12
    assert a.dfa == pol.step(pol.initial_dfa_state, sc.initial_state)
    with pytest.raises(ps.UserError):
        pol.action("b1=nowhere")


def test_a_session_steps_the_dfa_like_a_trace(tmp_path):
    """A run observed state by state: the session's DFA state and answers equal the CLI's
    `policy --trace` on the same states."""
    path = SPECS / "temporal3.toml"
    sc = ps.load(path)
    pol = ps.synth(sc).policy
    trace = [
        "b1=r2c0,b2=r2c1,b3=else,human=near",
        "b1=r2c0,b2=r2c1,b3=else,human=away",
        "b1=r2c0,b2=r2c1,b3=gripper,human=away",
        # r0c0 occupied while the human is away: the task's first stage is done.
        "b1=r2c0,b2=r2c1,b3=r0c0,human=away",
    ]
    assert trace[0] == sc.initial_state
    s = pol.session()
    answers = [s.observe(x) for x in trace]
    assert answers[0].dfa == answers[1].dfa == answers[2].dfa != answers[3].dfa
    f = tmp_path / "trace.txt"
    for k in range(1, len(trace) + 1):
        f.write_text("# observed so far\n" + "\n".join(trace[:k]) + "\n")
        c = cli("policy", str(path), "--state", trace[k - 1], "--trace", str(f))
        a = answers[k - 1]
        assert (a.dfa, a.action) == (c["dfa"], c["action"]) and abs(a.value - c["value"]) < 1e-12
    s.reset()
    assert s.dfa_state == pol.initial_dfa_state


def test_states_as_dicts():
    sc = ps.load(SPECS / "blocks3.toml")
    pol = ps.synth(sc).policy
    as_dict = dict(kv.split("=") for kv in sc.initial_state.split(","))
    assert pol.action(as_dict) == pol.action(sc.initial_state)


# --- harness ---------------------------------------------------------------------------


def test_repro_rows_and_files(tmp_path, at_root):
    rows = ps.repro(
        scenarios=["blocks3", "temporal3"],
        encodings=["object", "location"],
        engines=["symbolic", "explicit"],
        timeout=60,
        output=str(tmp_path),
    )
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows)
    t3 = [r for r in rows if r["scenario"] == "temporal3"]
    assert all(abs(r["pmax"] - TEMPORAL3) < 1e-6 for r in t3)
    assert (tmp_path / "table1.md").exists() and (tmp_path / "results.csv").exists()
    assert json.loads((tmp_path / "results.json").read_text()) == rows


def test_sweep_scale_and_a_collected_job_list(tmp_path, at_root):
    rows = ps.sweep(ps.load(SPECS / "blocks3.toml"), orderings=3, output=str(tmp_path / "sw"))
    assert len(rows) == 3 and {r["status"] for r in rows} == {"ok"}
    assert (tmp_path / "sw" / "best-ordering.toml").exists()
    with pytest.raises(TypeError):
        ps.sweep(ps.from_toml((SPECS / "blocks3.toml").read_text()))
    rows = ps.scale("tower", start=2, stop=3, encodings=["object"], engines=["symbolic"], output=str(tmp_path / "sc"))
    assert [r["blocks"] for r in rows] == [2, 3]
    jobs = tmp_path / "jobs.txt"
    assert ps.scale("tower", start=2, stop=3, encodings=["object"], engines=["symbolic"], output=str(tmp_path / "j"), emit_jobs=str(jobs)) == []
    for line in jobs.read_text().splitlines():
        subprocess.run(["bash", "-c", line], check=True)
    got = ps.collect(tmp_path / "j")
    strip = lambda rs: [{k: v for k, v in r.items() if k not in ("time_s", "peak_rss_bytes")} for r in rs]
    # Both runs wrote their instances in their own folders.
    for r in got + rows:
        r.pop("message", None)
    assert strip(got) == strip(rows)


# --- interrupts ------------------------------------------------------------------------


@pytest.fixture
def ctrl_c():
    """SIGINT raises KeyboardInterrupt, as in an interactive session (a background job of
    a non-interactive shell, such as CI, starts with SIGINT ignored)."""
    saved = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, saved)


def interrupt_after(seconds: float) -> None:
    threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT)).start()


def test_long_calls_release_the_gil():
    """Python keeps running while a synthesis works: a C call holding the GIL would stop
    this loop until it returned."""
    sc = ps.from_toml(ps.generate("tower", 9), "tower9")
    done = threading.Event()
    result = {}

    def work():
        # `object`: the default would take the quotient and finish within milliseconds.
        result["r"] = ps.synth(sc, encoding="object")
        done.set()

    t = threading.Thread(target=work)
    t.start()
    spins = 0
    while not done.is_set():
        spins += 1
        time.sleep(0.001)
    t.join()
    assert result["r"].report.pmax == 1.0
    assert spins > 50, spins


def test_ctrl_c_ends_a_long_synthesis_at_its_next_check(ctrl_c):
    sc = ps.from_toml(ps.generate("tower", 12), "tower12")
    interrupt_after(0.5)
    with pytest.raises(KeyboardInterrupt) as e:
        # `object`: the default would take the quotient and finish at once.
        ps.synth(sc, encoding="object", timeout=300)
    # The run stopped part-way, at a check of the cancel flag, and said where.
    assert "interrupted during" in str(e.value), str(e.value)
    # The package still works afterwards.
    assert ps.synth(ps.load(SPECS / "blocks3.toml")).report.pmax == 1.0


def test_ctrl_c_stops_the_harness_and_its_child(tmp_path, at_root, ctrl_c):
    interrupt_after(1.0)
    with pytest.raises(KeyboardInterrupt) as e:
        ps.scale("tower", start=12, stop=14, encodings=["object"], engines=["symbolic"], timeout=300, output=str(tmp_path))
    assert "harness stopped its running child" in str(e.value), str(e.value)


# --- the README's example --------------------------------------------------------------


def test_the_readme_example_runs(at_root, capsys):
    readme = (ROOT / "README.md").read_text()
    m = re.search(r"```python\n(.*?)```", readme, re.S)
    assert m, "README has a Python example"
    code = m.group(1)
    assert len(code.strip().splitlines()) <= 6
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert out.strip(), "the example prints something"


def test_paths_are_accepted_wherever_a_scenario_is():
    path = SPECS / "temporal3.toml"
    by_object = ps.synth(ps.load(path), encoding="object").report.to_dict()
    for given in (path, str(path)):
        r = ps.synth(given, encoding="object").report.to_dict()
        assert r["pmax_bounds"] == by_object["pmax_bounds"], given
        assert r["product_states"] == by_object["product_states"], given
    assert ps.explore(path).mdp_states == ps.explore(ps.load(path)).mdp_states
    assert ps.dfa(path).states == ps.dfa(ps.load(path)).states == ps.dfa(str(path)).states
    # A str that names no file is a formula.
    assert ps.dfa("F a & F b").states == 4
    with pytest.raises(TypeError):
        ps.synth(42)


def test_reports_read_well_in_a_shell_and_a_notebook():
    r = ps.synth(SPECS / "games" / "handoff.toml", human="stochastic-adversarial", max_interventions=1000)
    text = repr(r.report)
    assert text.startswith("Report(scenario: handoff")
    assert "Pmaxmin" in text and "saturated at: 2" in text, text
    html = r._repr_html_()
    assert html.startswith("<table>") and "Pmaxmin" in html and "&lt;=" in html, html
    assert repr(ps.dfa("F a")).startswith("Dfa('F a': 2 states")
