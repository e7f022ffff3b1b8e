"""Reading data files with field-level error messages, and atomic writes.

Every accessor of :class:`Node` raises :class:`~pregrasp.errors.PregraspInputError` naming the
file, the dotted field path, what is wrong and what would be right.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Any

import yaml

from .errors import PregraspInputError

_MISSING = object()


def load_yaml(path: str | Path) -> Node:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise PregraspInputError(
            path, "<file>", f"cannot be read ({e.strerror})", "a readable YAML file"
        ) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise PregraspInputError(path, "<file>", f"is not valid YAML{where}", "a YAML mapping") from None
    if not isinstance(data, dict):
        raise PregraspInputError(path, "<top level>", f"is a {type(data).__name__}", "a YAML mapping")
    return Node(data, path, "")


class Node:
    """A mapping read from a file, with the path of fields that led to it."""

    def __init__(self, data: dict, source: str | Path, path: str):
        self.data = data
        self.source = source
        self.path = path

    def field(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, problem: str, expected: str = "") -> PregraspInputError:
        return PregraspInputError(self.source, self.field(key), problem, expected)

    def has(self, key: str) -> bool:
        return key in self.data and self.data[key] is not None

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        if key not in self.data or self.data[key] is None:
            if default is _MISSING:
                raise self.error(key, "is missing", "this field to be present")
            return default
        return self.data[key]

    def mapping(self, key: str, optional: bool = False) -> Node:
        if optional and not self.has(key):
            return Node({}, self.source, self.field(key))
        v = self.raw(key)
        if not isinstance(v, dict):
            raise self.error(key, f"is a {type(v).__name__}", "a mapping")
        return Node(v, self.source, self.field(key))

    def nodes(self, key: str, default: Any = _MISSING) -> list[Node]:
        v = self.raw(key, default)
        if not isinstance(v, list):
            raise self.error(key, f"is a {type(v).__name__}", "a list")
        out = []
        for i, item in enumerate(v):
            if not isinstance(item, dict):
                raise self.error(f"{key}[{i}]", f"is a {type(item).__name__}", "a mapping")
            out.append(Node(item, self.source, self.field(f"{key}[{i}]")))
        return out

    def string(self, key: str, default: Any = _MISSING, choices=None) -> str:
        v = self.raw(key, default)
        if not isinstance(v, str):
            raise self.error(key, f"is {v!r}", "a string")
        if choices is not None and v not in choices:
            raise self.error(key, f"is {v!r}", "one of " + ", ".join(map(repr, choices)))
        return v

    def number(self, key: str, default: Any = _MISSING, positive=False, nonnegative=False) -> float:
        v = self.raw(key, default)
        return _check_number(self, key, v, positive, nonnegative)

    def vector(
        self, key: str, n: int | None, default: Any = _MISSING, positive=False, nonnegative=False
    ) -> list[float]:
        v = self.raw(key, default)
        what = f"a list of {n} numbers" if n else "a list of numbers"
        if not isinstance(v, list | tuple) or (n is not None and len(v) != n):
            raise self.error(key, f"is {v!r}", what)
        return [_check_number(self, f"{key}[{i}]", x, positive, nonnegative) for i, x in enumerate(v)]

    def unknown_keys(self, allowed) -> None:
        extra = sorted(set(self.data) - set(allowed))
        if extra:
            raise self.error(extra[0], "is not a known field", "one of " + ", ".join(sorted(allowed)))


def _check_number(node: Node, key: str, v: Any, positive: bool, nonnegative: bool) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise node.error(key, f"is {v!r}", "a number")
    v = float(v)
    if not math.isfinite(v):
        raise node.error(key, f"is {v}", "a finite number")
    if positive and v <= 0:
        raise node.error(key, f"is {v:g}", "a positive number")
    if nonnegative and v < 0:
        raise node.error(key, f"is {v:g}", "a number >= 0")
    return v


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write a file so that readers see either the old or the whole new content."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
