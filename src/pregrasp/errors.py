"""Errors for bad input: one message naming the file, the field, what is wrong and what is right."""

from __future__ import annotations

from pathlib import Path


class PregraspInputError(ValueError):
    """A malformed file or an impossible request.

    The message always reads ``<file>: <field>: <what is wrong>; expected <what would be right>``
    so that the CLI can print it alone (exit code 2) without a traceback.
    """

    def __init__(self, source: str | Path | None, field: str, problem: str, expected: str = ""):
        self.source = str(source) if source is not None else "<input>"
        self.field = field
        self.problem = problem
        self.expected = expected
        msg = f"{self.source}: {field}: {problem}"
        if expected:
            msg += f"; expected {expected}"
        super().__init__(msg)

    def __reduce__(self):  # picklable across processes (a benchmark worker's error reaches the parent)
        return (type(self), (self.source, self.field, self.problem, self.expected))


class BenchmarkInterrupted(Exception):
    """SIGINT during a benchmark: ``kept`` of ``total`` cases are in the results file."""

    def __init__(self, kept: int, total: int, results: Path):
        super().__init__(f"interrupted; {kept} of {total} cases kept in {results}; resume with --resume")
        self.kept, self.total, self.results = kept, total, results


class BenchmarkError(RuntimeError):
    """A case raised: the run stops with that case's error (the finished cases are kept)."""


# A Ctrl-C is not always delivered: Python raises KeyboardInterrupt at the next bytecode, and where
# that is inside a callback from C (numba's object cache while it compiles, trimesh's optional
# imports) the exception is printed as "ignored" and the work goes on. The CLI's handler therefore
# also records it, and nothing is written once it has been seen (check_interrupt before a rename).
_SIGINT: list = []


def on_sigint(signum=None, frame=None) -> None:
    """SIGINT handler: record the interrupt, then raise it."""
    _SIGINT.append(True)
    raise KeyboardInterrupt


def note_sigint() -> None:
    _SIGINT.append(True)


def clear_sigint() -> None:
    _SIGINT.clear()


def sigint_seen() -> bool:
    return bool(_SIGINT)


def check_interrupt() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C was seen (even one a C callback swallowed)."""
    if _SIGINT:
        raise KeyboardInterrupt
