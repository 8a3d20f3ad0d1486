"""probsynth: probabilistic synthesis for robot manipulation domains, from Python.

The Rust library is the one implementation; this package converts. Every option of the
command line is a keyword argument here (``max_nodes=5`` is ``--max-nodes 5``, ``plain=True``
is ``--plain``, a list is comma-separated), parsed by the CLI's own definitions, so defaults
and error messages are the CLI's.

>>> import probsynth as ps
>>> sc = ps.load("specs/blocks4.toml")
>>> r = ps.synth(sc, encoding="location")
>>> r.report.pmax_bounds            # an interval that contains the exact Pmax
>>> r.policy.action("b1=left,b2=right,b3=else,b4=else")

Long calls release the GIL and end with ``KeyboardInterrupt`` on Ctrl-C, or with
:class:`LimitError` (``limit == "--max-memory"``) once the process's resident memory passes
``max_memory`` (default: 90 % of the physical memory). Errors are
:class:`UserError` (a malformed scenario, formula or option: the CLI's exit status 1) and
:class:`LimitError` (a limit ended the run: exit status 2, with ``limit`` and ``phase``),
both :class:`ProbsynthError`.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import asdict, dataclass, fields
from typing import Any, Dict, List, Mapping, Optional, Union

from . import _native
from ._native import LimitError, ProbsynthError, Scenario, UserError

__version__: str = _native.__version__

__all__ = [
    "Scenario",
    "load",
    "from_toml",
    "generate",
    "dfa",
    "explore",
    "synth",
    "Report",
    "DdSizes",
    "PhaseTimes",
    "Dfa",
    "Explored",
    "Synthesis",
    "Policy",
    "Answer",
    "PolicySession",
    "repro",
    "sweep",
    "scale",
    "collect",
    "ProbsynthError",
    "UserError",
    "LimitError",
]

State = Union[str, Mapping[str, str]]
"""An observed state: ``"red=top,blue=else,human=near"`` or ``{"red": "top", ...}``."""


def _state(s: State) -> str:
    if isinstance(s, str):
        return s
    return ",".join(f"{k}={v}" for k, v in s.items())


def _from_dict(cls: Any, d: Mapping[str, Any]) -> Any:
    """A dataclass from a dict, ignoring keys it does not know (newer reports)."""
    names = {f.name for f in fields(cls)}
    return cls(**{k: v for k, v in d.items() if k in names})


class _ToDict:
    def to_dict(self) -> Dict[str, Any]:
        """The object as plain dicts and lists (the CLI's JSON)."""
        return asdict(self)  # type: ignore[call-overload]


def load(path: Union[str, "os.PathLike[str]"]) -> Scenario:
    """Reads and validates a scenario file (SPEC 2)."""
    return Scenario.load(os.fspath(path))


def from_toml(text: str, name: str = "inline") -> Scenario:
    """Validates scenario text; ``name`` is used where the text has none."""
    return Scenario.from_toml(text, name)


@dataclass(frozen=True, repr=False)
class Dfa(_ToDict):
    """The minimal DFA of a task (the CLI's ``dfa --json``)."""

    formula: str
    states: int
    initial: int
    accepting: List[int]
    atoms: List[str]
    transitions: List[Dict[str, Any]]
    time_s: float
    output_s: float = 0.0
    accepting_count: int = 0
    transition_count: int = 0

    def __repr__(self) -> str:
        return (
            f"Dfa({self.formula!r}: {self.states} states, {len(self.accepting)} accepting, "
            f"{len(self.transitions)} transitions, {self.time_s:.3f} s)"
        )


def generate(family: str, blocks: int, **options: Any) -> str:
    """A scenario of a scalable family (``tower``, ``arches``, ``pyramid``, ...) as TOML
    text, as ``probsynth gen`` writes it; options ``rows``, ``cols``, ``goal``,
    ``success``, ``noop``. Read it with :func:`from_toml`."""
    return _native.generate(family, blocks, **options)


ScenarioLike = Union[Scenario, str, "os.PathLike[str]"]
"""A scenario, or the path of a scenario file (``str`` or :class:`os.PathLike`)."""


def _scenario(scenario: ScenarioLike) -> Scenario:
    """The scenario itself, or the one a path names (read with :func:`load`)."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        return load(scenario)
    raise TypeError(
        f"expected a Scenario or the path of a scenario file, not {type(scenario).__name__}"
    )


def dfa(task: Union[str, "os.PathLike[str]", Scenario]) -> Dfa:
    """The minimal DFA of an LTLf formula, or of a scenario's task: a :class:`Scenario`,
    an :class:`os.PathLike`, or a ``str`` that names an existing file are scenarios; any
    other ``str`` is a formula."""
    if isinstance(task, os.PathLike) or (isinstance(task, str) and os.path.isfile(task)):
        task = load(task)
    formula = task.task if isinstance(task, Scenario) else task
    return _from_dict(Dfa, json.loads(_native.dfa(formula)))


@dataclass(frozen=True)
class Explored(_ToDict):
    """The size of a scenario's reachable MDP (the CLI's ``explore --json``)."""

    scenario: str
    mdp_states: int
    state_action_pairs: int
    transitions: int
    time_s: float


def explore(scenario: ScenarioLike, *, progress: bool = False, **options: Any) -> Explored:
    """Enumerates the reachable MDP (explicit engine); options ``timeout``,
    ``max_states``, ``max_nodes``."""
    return _from_dict(
        Explored, json.loads(_native.explore(_scenario(scenario), progress, **options))
    )


@dataclass(frozen=True)
class DdSizes(_ToDict):
    """Decision-diagram sizes of a symbolic run."""

    transition: int
    relation: str
    reachable: int
    peak_live: int


@dataclass(frozen=True)
class PhaseTimes(_ToDict):
    """Seconds per phase."""

    parse: float = 0.0
    dfa: float = 0.0
    build: float = 0.0
    reach: float = 0.0
    product: float = 0.0
    precompute: float = 0.0
    solve: float = 0.0
    policy: float = 0.0
    total: float = 0.0


@dataclass(frozen=True, repr=False)
class Report(_ToDict):
    """The report of a synthesis run (SPEC 8, the CLI's ``synth --json``).

    ``pmax_bounds`` is an interval that contains the exact maximal probability (sound
    answers are the default; with ``plain=True`` it is ``None`` and ``pmax`` is a stopping
    rule's guess).
    """

    scenario: str
    engine: str
    encoding: str
    ordering: Optional[str]
    pmax: float
    pmax_bounds: Optional[List[float]]
    method: str
    solver: Optional[str]
    blocks: int
    horizon: Optional[int]
    dfa_states: int
    mdp_states: int
    product_states: int
    iterations: int
    residual: float
    dd: Optional[DdSizes]
    times_s: PhaseTimes
    peak_rss_bytes: int
    policy_value: Optional[float]
    initial_action: Optional[str]
    realizable: Optional[bool] = None
    winning_states: Optional[int] = None
    max_interventions: Optional[int] = None
    classes: Optional[List[str]] = None
    encoding_choice: Optional[str] = None
    saturated_at: Optional[int] = None
    solved_with: Optional[int] = None

    def to_dict(self) -> Dict[str, Any]:
        """The report as the CLI's ``synth --json`` writes it (the reactive-only and the
        class-only keys only where they apply)."""
        d = asdict(self)
        for k in (
            "realizable",
            "winning_states",
            "max_interventions",
            "classes",
            "encoding_choice",
            "saturated_at",
            "solved_with",
        ):
            if d[k] is None:
                del d[k]
        return d

    def _rows(self) -> List[tuple]:
        """The report's headline as (name, value) rows, for its repr and HTML."""
        name = "Pmaxmin" if self.max_interventions is not None and self.realizable is None else "Pmax"
        if self.realizable is not None:
            answer = "realizable" if self.realizable else "not realizable"
        elif self.pmax_bounds is not None:
            lo, hi = self.pmax_bounds
            answer = f"{lo:.9g} <= {name} <= {hi:.9g}"
        else:
            answer = f"{name} ~ {self.pmax:.9g} (plain rule: no bound)"
        rows = [
            ("scenario", self.scenario),
            ("answer", answer),
            ("engine", f"{self.engine}, encoding {self.encoding}"),
            ("method", self.method),
            ("states", f"{self.mdp_states} MDP, {self.product_states} product, {self.dfa_states} DFA"),
            ("time", f"{self.times_s.total:.3f} s (solve {self.times_s.solve:.3f} s)"),
        ]
        if self.initial_action is not None:
            rows.insert(2, ("first action", self.initial_action))
        if self.saturated_at is not None:
            rows.append(("saturated at", str(self.saturated_at)))
        return rows

    def __repr__(self) -> str:
        rows = self._rows()
        return "Report(" + ", ".join(f"{k}: {v}" for k, v in rows) + ")"

    def _repr_html_(self) -> str:
        import html

        cells = "".join(
            f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
            f"<td style='text-align:left'>{html.escape(str(v))}</td></tr>"
            for k, v in self._rows()
        )
        return f"<table>{cells}</table>"

    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Report":
        """A report from the CLI's JSON."""
        d = dict(d)
        d["dd"] = _from_dict(DdSizes, d["dd"]) if d.get("dd") else None
        d["times_s"] = _from_dict(PhaseTimes, d.get("times_s") or {})
        return _from_dict(Report, d)


@dataclass(frozen=True)
class Answer(_ToDict):
    """The policy's answer in one product state."""

    state: str
    dfa: int
    action: Optional[str]
    """The concrete robot action; ``None`` when the task is satisfied."""
    value: float
    """Pmax from this product state."""
    target: bool
    policy_action: Optional[str] = None
    """The action as a quotient policy holds it (``pick_from(l)``), when it differs."""


class Policy:
    """An optimal policy: the robot's action in any reachable product state."""

    def __init__(self, native: Any) -> None:
        self._p = native

    @property
    def pmax(self) -> float:
        """Pmax from the initial state (the lower bound under sound answers)."""
        return self._p.pmax

    @property
    def initial_dfa_state(self) -> int:
        """The DFA state before anything is observed."""
        return self._p.initial_dfa_state

    def step(self, dfa_state: int, state: State) -> int:
        """The DFA state after observing ``state`` in ``dfa_state``."""
        return self._p.step(dfa_state, _state(state))

    def action(self, state: State, dfa_state: Optional[int] = None) -> Answer:
        """The answer in ``state``. ``dfa_state`` is the DFA state after reading the
        state's label; without it the state is taken as the first of a run (as
        ``probsynth policy --state`` does). Raises :class:`UserError` for a malformed or
        unreachable state."""
        s = _state(state)
        q = self.step(self.initial_dfa_state, s) if dfa_state is None else dfa_state
        got = self._p.lookup(s, q)
        if got is None:
            raise UserError(self._p.unreachable_message(s, q))
        return _from_dict(Answer, json.loads(got))

    def session(self) -> "PolicySession":
        """A run-time loop like ``probsynth serve``: observe states, get actions; the DFA
        state is tracked across observations."""
        return PolicySession(self)


class PolicySession:
    """Observed states in, actions out, the DFA stepped along (``probsynth serve``)."""

    def __init__(self, policy: Policy) -> None:
        self.policy = policy
        self.dfa_state: int = policy.initial_dfa_state

    def observe(self, state: State) -> Answer:
        """Steps the DFA on the observation, then answers it."""
        self.dfa_state = self.policy.step(self.dfa_state, state)
        return self.policy.action(state, self.dfa_state)

    def reset(self) -> None:
        """Starts a new run."""
        self.dfa_state = self.policy.initial_dfa_state


@dataclass(frozen=True, repr=False)
class Synthesis:
    """What :func:`synth` returns: the report and, for the unbounded probabilistic
    objective, the policy."""

    report: Report
    policy: Optional[Policy]

    def __repr__(self) -> str:
        return f"Synthesis({self.report!r}, policy={'yes' if self.policy else 'none'})"

    def _repr_html_(self) -> str:
        return self.report._repr_html_()


def synth(scenario: ScenarioLike, *, progress: bool = False, **options: Any) -> Synthesis:
    """Pmax and an optimal policy. Options are the CLI's ``synth`` flags: ``engine``,
    ``encoding``, ``ordering`` (a file), ``groups``, ``state_order``, ``interleave``,
    ``bits``, ``relation``, ``solver``, ``epsilon``, ``relative``, ``max_iterations``,
    ``method``, ``plain``, ``sound_method``, ``no_topological``, ``fastest``, ``horizon``,
    ``human`` (``"adversarial"`` for reactive synthesis, ``"stochastic-adversarial"`` for
    the stochastic game, either engine: ``pmax`` is then ``Pmaxmin_K``),
    ``max_interventions``,
    ``adversarial_failures``, ``timeout``, ``max_states``, ``max_nodes``, ``max_memory``.
    ``scenario`` is a :class:`Scenario` or the path of a scenario file.
    ``progress=True`` draws the phases on stderr."""
    text, native = _native.synth(_scenario(scenario), progress, **options)
    return Synthesis(
        Report.from_dict(json.loads(text)), Policy(native) if native is not None else None
    )


def _program() -> List[str]:
    """How the harness starts its children: this interpreter running this package."""
    return [sys.executable, "-m", "probsynth"]


def _harness(command: str, positional: List[str], progress: bool, options: Any) -> List[Dict[str, Any]]:
    records, _text = _native.harness_run(command, positional, _program(), progress, **options)
    return json.loads(records)


def _path(scenario: Union[str, "os.PathLike[str]", Scenario]) -> str:
    if isinstance(scenario, Scenario):
        if scenario.path is None:
            raise TypeError(
                "the harness runs each combination in a child process that reads the "
                "scenario from a file: give a path, or a Scenario loaded with load()"
            )
        return scenario.path
    return os.fspath(scenario)


def repro(*, progress: bool = False, **options: Any) -> List[Dict[str, Any]]:
    """Table I: scenarios x encodings x engines, each in a child process with the limits;
    the rows (one dict per combination, ready for ``pandas.DataFrame``). Writes the
    table, CSV, JSON and plots to ``output`` (default ``probsynth-out``). Options are the
    CLI's ``repro`` flags (``scenarios``, ``encodings``, ``engines``, ``solvers``,
    ``relations``, ``reactive``, ``timeout``, ``mem_limit``, ``output``, ``emit_jobs``)."""
    return _harness("repro", [], progress, options)


def sweep(
    scenario: Union[str, "os.PathLike[str]", Scenario], *, progress: bool = False, **options: Any
) -> List[Dict[str, Any]]:
    """Many variable orderings of one scenario; the rows. Options are the CLI's ``sweep``
    flags (``orderings``, ``seed``, ``strategy``, ``encoding``, ``relation``, ``timeout``,
    ``mem_limit``, ``output``, ``emit_jobs``)."""
    return _harness("sweep", [_path(scenario)], progress, options)


def scale(family: str, *, progress: bool = False, **options: Any) -> List[Dict[str, Any]]:
    """Growing members of a family (``from_``/``to`` as ``**{"from": 2, "to": 5}`` or
    ``start``/``stop``); the rows. Options are the CLI's ``scale`` flags."""
    if "start" in options:
        options["from"] = options.pop("start")
    if "stop" in options:
        options["to"] = options.pop("stop")
    return _harness("scale", [family], progress, options)


def collect(directory: Union[str, "os.PathLike[str]"]) -> List[Dict[str, Any]]:
    """The rows of a job list's results folder (written with ``emit_jobs=...``), missing
    jobs marked ``"missing"``; also writes the tables and plots there."""
    return _harness("collect", [os.fspath(directory)], False, {})
