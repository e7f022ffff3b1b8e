"""Reading data files with field-level error messages, and atomic writes.

Every accessor of :class:`Node` raises :class:`~pregrasp.errors.PregraspInputError` naming the
file, the dotted field path, what is wrong and what would be right.

YAML is read by :class:`StrictLoader` (PyYAML's safe loader, hardened, over libyaml's parser where
PyYAML has it): the file must be UTF-8
text of at most ``MAX_FILE_BYTES``; aliases are refused (no "billion laughs"), nesting is limited
to ``MAX_DEPTH`` levels, a key given twice in one mapping is an error, and numbers are read as
YAML 1.2 reads them (``8e-1`` and ``1e3`` are numbers, not strings).
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import math
import os
import re
import tempfile
from pathlib import Path
from typing import Any

import yaml

from .errors import PregraspInputError, check_interrupt

_MISSING = object()
MAX_FILE_BYTES = 4 * 1024 * 1024  # far beyond any scene, robot or settings file
MAX_DEPTH = 32  # nesting levels of mappings and lists (real files use fewer than 8)


class _Refusal(Exception):
    """A structural refusal while composing YAML: (line, column, problem, expected)."""

    def __init__(self, mark, problem: str, expected: str):
        super().__init__(problem)
        self.mark, self.problem, self.expected = mark, problem, expected


class _Strict(yaml.composer.Composer, yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
    """Safe YAML with no aliases, bounded nesting, unique keys and YAML 1.2 floats: PyYAML's own
    composer and constructor with those checks, over either parser (:func:`_loader`)."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            ev = self.peek_event()
            raise _Refusal(
                ev.start_mark, f"uses the alias *{ev.anchor}", "plain YAML without anchors and aliases"
            )
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Refusal(
                    self.peek_event().start_mark,
                    f"nests deeper than {MAX_DEPTH} levels",
                    "a scene, robot or settings file (a few levels of mappings and lists)",
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                dup = key in seen
            except TypeError:  # an unhashable key: PyYAML's own error says so
                break
            if dup:
                raise _Refusal(key_node.start_mark, f"gives the key {key!r} twice", "each key once")
            seen.add(key)
        return super().construct_mapping(node, deep)


# YAML 1.2 floats: an exponent without a decimal point (1e3, 8e-1) is a number too
_Strict.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


class PyParser(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser):
    """PyYAML's pure-Python reader, scanner and parser (what its SafeLoader is made of)."""

    def __init__(self, stream):
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)


def _loader(parser) -> type:
    """The strict loader (:class:`_Strict`) over ``parser``'s events."""

    def __init__(self, stream):
        parser.__init__(self, stream)
        yaml.composer.Composer.__init__(self)
        yaml.constructor.SafeConstructor.__init__(self)
        yaml.resolver.Resolver.__init__(self)
        self._depth = 0

    return type("StrictLoader", (_Strict, parser), {"__init__": __init__})


# libyaml's scanner and parser where PyYAML has them (2.4x faster on the shipped files), under
# PyYAML's own composer, so that every node passes through _Strict's checks
StrictLoader = _loader(yaml.cyaml.CParser if getattr(yaml, "__with_libyaml__", False) else PyParser)


def parse_yaml(text: bytes | str, path: str | Path, loader: type | None = None) -> Any:
    """YAML text (bytes must be UTF-8) as Python data; PregraspInputError for anything refused.
    ``loader``: another strict loader (:func:`_loader` over PyYAML's pure-Python parser, say)."""
    path = Path(path)
    if isinstance(text, bytes):
        if len(text) > MAX_FILE_BYTES:
            raise PregraspInputError(
                path, "<file>", f"is {len(text)} bytes", f"a file of at most {MAX_FILE_BYTES} bytes"
            )
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as e:
            raise PregraspInputError(
                path,
                "<file>",
                f"is not UTF-8 text (byte {e.start} is 0x{text[e.start]:02x})",
                "a UTF-8 YAML file",
            ) from None
    if "\x00" in text:
        raise PregraspInputError(path, "<file>", "contains NUL bytes", "a UTF-8 YAML text file")
    try:
        return yaml.load(text, Loader=loader or StrictLoader)  # noqa: S506 (a strict SafeLoader)
    except _Refusal as e:
        where = f" at line {e.mark.line + 1}, column {e.mark.column + 1}" if e.mark else ""
        raise PregraspInputError(path, "<file>", f"{e.problem}{where}", e.expected) from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        if "nesting depth" in str(getattr(e, "problem", "")):  # libyaml's own bound on flow nesting
            raise PregraspInputError(
                path,
                "<file>",
                f"nests deeper than {MAX_DEPTH} levels{where}",
                "a scene, robot or settings file",
            ) from None
        raise PregraspInputError(path, "<file>", f"is not valid YAML{where}", "a YAML mapping") from None
    except RecursionError:  # deep flow collections recurse in the scanner before composing
        raise PregraspInputError(
            path, "<file>", "nests too deeply", "a scene, robot or settings file"
        ) from None


_TRACKING: list[list] = []


@contextlib.contextmanager
def track_reads():
    """Collect the paths of the data files read inside the block (:func:`load_yaml`, and others
    through :func:`note_read`), for caches keyed by the content of what they were built from."""
    files: list = []
    _TRACKING.append(files)
    try:
        yield files
    finally:
        _TRACKING.remove(files)


def note_read(path: str | Path) -> None:
    """Record a file read by other means than :func:`load_yaml` (a URDF, an SRDF)."""
    for files in _TRACKING:
        files.append(Path(path))


def file_digest(path: str | Path) -> str | None:
    """SHA-256 of a file's bytes (None when it cannot be read)."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def load_yaml(path: str | Path) -> Node:
    path = Path(path)
    note_read(path)
    try:
        with open(path, "rb") as f:
            text = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise PregraspInputError(
            path, "<file>", f"cannot be read ({e.strerror})", "a readable YAML file"
        ) from None
    data = parse_yaml(text, path)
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

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        v = self.raw(key, default)
        if not isinstance(v, bool):
            raise self.error(key, f"is {v!r}", "true or false")
        return v

    def number(
        self, key: str, default: Any = _MISSING, positive=False, nonnegative=False, bound=None, unit=""
    ) -> float:
        """A finite number; ``bound``: its magnitude at most this (a physical bound, in ``unit``);
        every number is at most MAX_MAGNITUDE in magnitude whatever the field."""
        v = self.raw(key, default)
        return _check_number(self, key, v, positive, nonnegative, bound, unit)

    def vector(
        self,
        key: str,
        n: int | None,
        default: Any = _MISSING,
        positive=False,
        nonnegative=False,
        bound=None,
        unit="",
    ) -> list[float]:
        v = self.raw(key, default)
        what = f"a list of {n} numbers" if n else "a list of numbers"
        if not isinstance(v, list | tuple) or (n is not None and len(v) != n):
            shown = repr(v) if len(repr(v)) <= 60 else repr(v)[:57] + "..."
            raise self.error(key, f"is {shown}", what)
        return [
            _check_number(self, f"{key}[{i}]", x, positive, nonnegative, bound, unit) for i, x in enumerate(v)
        ]

    def unknown_keys(self, allowed) -> None:
        extra = sorted(set(self.data) - set(allowed))
        if extra:
            raise self.error(extra[0], "is not a known field", "one of " + ", ".join(sorted(allowed)))


MAX_MAGNITUDE = 1e6  # no number in any data file is larger than this in magnitude


def _check_number(
    node: Node, key: str, v: Any, positive: bool, nonnegative: bool, bound=None, unit=""
) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        shown = repr(v) if len(repr(v)) <= 60 else repr(v)[:57] + "..."
        raise node.error(key, f"is {shown}", "a number")
    try:
        v = float(v)
    except OverflowError:  # an integer too large for a float
        raise node.error(key, "is an integer beyond any physical value", "a number") from None
    if not math.isfinite(v):
        raise node.error(key, f"is {v}", "a finite number")
    limit = MAX_MAGNITUDE if bound is None else min(bound, MAX_MAGNITUDE)
    if abs(v) > limit:
        raise node.error(key, f"is {v:g}{unit}", f"a magnitude of at most {limit:g}{unit}")
    if positive and v <= 0:
        raise node.error(key, f"is {v:g}", "a positive number")
    if nonnegative and v < 0:
        raise node.error(key, f"is {v:g}", "a number >= 0")
    return v


FULL = (errno.ENOSPC, errno.EDQUOT)  # the disk (or the user's quota) is full


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def _output_error(path: Path, problem: str) -> PregraspInputError:
    return PregraspInputError(path, "<output>", problem, "a file path in a writable directory")


def move_into_place(tmp: str | Path, path: str | Path) -> None:
    """Rename a finished temporary file onto ``path``, unless a Ctrl-C was seen on the way (even
    one a C callback swallowed): then nothing is put in place and KeyboardInterrupt is raised."""
    check_interrupt()
    os.replace(tmp, path)


def temp_beside(path: Path) -> tuple[int, str]:
    """A temporary file next to ``path`` with the permissions a new file would get (the umask),
    not mkstemp's 0600; PregraspInputError naming ``path`` when it cannot be created."""
    if str(path) in ("", "."):
        raise _output_error(path, "is empty")
    if path.is_dir():
        raise _output_error(path, "is a directory")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as e:
        raise _output_error(path, f"cannot be written ({e.strerror or e})") from None
    try:
        os.fchmod(fd, 0o666 & ~_umask())
    except OSError:
        pass
    return fd, tmp


def write_texts_atomic(files: list[tuple[str | Path, str]]) -> None:
    """Write several files as a set: every one to a temporary file first, then all renamed in the
    given order (put the file that names the others last), so that an interruption before the
    renames leaves the old set, and an error leaves no temporary file."""
    temps: list[tuple[str, Path]] = []
    try:
        for path, text in files:
            path = Path(path)
            fd, tmp = temp_beside(path)
            temps.append((tmp, path))
            try:
                with os.fdopen(fd, "w", encoding="utf-8") as f:
                    f.write(text)
                    f.flush()
                    os.fsync(f.fileno())
            except OSError as e:
                if e.errno in FULL:  # not the path's fault: the CLI says the disk is full
                    raise OSError(e.errno, e.strerror, str(path)) from None
                raise _output_error(path, f"cannot be written ({e.strerror or e})") from None
        check_interrupt()  # a Ctrl-C seen (even one swallowed on the way): the old set stays
        for tmp, path in temps:
            try:
                os.replace(tmp, path)
            except OSError as e:
                raise _output_error(path, f"cannot be written ({e.strerror or e})") from None
    finally:
        for tmp, _ in temps:
            Path(tmp).unlink(missing_ok=True)


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write a file so that readers see either the old or the whole new content."""
    write_texts_atomic([(path, text)])


def json_safe(v):
    """Data with NaN and infinities as None (JSON null: "no finite value"), numpy scalars and
    arrays as Python numbers and lists, so that json.dumps(..., allow_nan=False) always works."""
    if isinstance(v, dict):
        return {str(k): json_safe(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [json_safe(x) for x in v]
    if hasattr(v, "tolist") and not isinstance(v, str):  # numpy scalars and arrays
        return json_safe(v.tolist())
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if v is None or isinstance(v, str | int | float):
        return v
    return str(v)  # paths and other plain values by their text


def dumps_json(data, indent: int | None = None) -> str:
    """Strict JSON (RFC 8259): no NaN or Infinity tokens; see :func:`json_safe`."""
    return json.dumps(json_safe(data), indent=indent, allow_nan=False)


def append_jsonl(path: str | Path, row: dict) -> None:
    """Append one JSON object as a line, durably (flushed and synced before returning): a long run
    keeps every row it finished, whatever interrupts it. A row that cannot be written whole (the
    disk full) is cut off again before the OSError is raised: the file keeps its complete rows."""
    data = memoryview((dumps_json(row) + "\n").encode())
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_CLOEXEC, 0o666)
    try:
        end = os.lseek(fd, 0, os.SEEK_END)
        try:
            while data:
                data = data[os.write(fd, data) :]
            os.fsync(fd)
        except OSError as e:  # the disk full, say: the file again ends at its last complete row
            with contextlib.suppress(OSError):
                os.ftruncate(fd, end)
            raise OSError(e.errno, e.strerror, str(path)) from None
    finally:
        os.close(fd)
