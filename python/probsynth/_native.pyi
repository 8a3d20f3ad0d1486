"""Type stubs of the Rust extension (``probsynth._native``). Use the typed wrappers in
``probsynth`` rather than these functions: they return JSON text."""

from typing import Any, List, Optional, Tuple

__version__: str

class ProbsynthError(Exception):
    """Anything that ends a probsynth call early."""

    kind: str
    """``"user"`` or ``"limit"``."""
    exit_code: int
    """The CLI's exit status for this error (1 or 2)."""
    limit: Optional[str]
    """For a limit: its name (``--timeout``, ``--max-nodes``, ...)."""
    phase: Optional[str]
    """For a limit: the phase it ended."""

class UserError(ProbsynthError):
    """A malformed scenario, formula, option or file (exit status 1)."""

class LimitError(ProbsynthError):
    """A limit ended the run (exit status 2)."""

class Scenario:
    """A validated scenario (domain and task)."""

    @staticmethod
    def load(path: str) -> "Scenario":
        """Reads and validates a scenario file."""
    @staticmethod
    def from_toml(text: str, name: str = "inline") -> "Scenario":
        """Validates scenario text (TOML)."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def path(self) -> Optional[str]:
        """The file it was read from (``None`` for text)."""
    @property
    def task(self) -> str:
        """The LTLf task as probsynth prints it."""
    @property
    def objects(self) -> List[str]: ...
    @property
    def locations(self) -> List[str]: ...
    @property
    def initial_state(self) -> str:
        """The initial state in the ``--state`` syntax."""

class Policy:
    """A policy (native half of :class:`probsynth.Policy`)."""

    @property
    def pmax(self) -> float: ...
    @property
    def initial_dfa_state(self) -> int: ...
    @property
    def dfa_states(self) -> int: ...
    def step(self, q: int, state: str) -> int: ...
    def lookup(self, state: str, q: int) -> Optional[str]: ...
    def unreachable_message(self, state: str, q: int) -> str: ...

def dfa(formula: str) -> str: ...
def explore(scenario: Scenario, progress: bool = False, **options: Any) -> str: ...
def synth(
    scenario: Scenario, progress: bool = False, **options: Any
) -> Tuple[str, Optional[Policy]]: ...
def harness_run(
    command: str,
    positional: List[str],
    program: List[str],
    progress: bool = False,
    **options: Any,
) -> Tuple[str, str]: ...
def generate(family: str, blocks: int, **options: Any) -> str: ...
def main(args: List[str]) -> int:
    """The command line; returns the exit status."""
