"""Work done once: content-addressed artefacts on disk (a scene's push lattice, its cost field from
the object's start, a book task's start set).

An artefact's key is a SHA-256 of what shapes it: its kind, the scene's content
(:meth:`Scene.fingerprint`, the robot included), the options it was built with, and the package's
source (:func:`code_digest`: a change to the code makes new keys, so no stale artefact is ever
read). The directory is ``~/.cache/pregrasp`` (or $PREGRASP_CACHE, or the ``root`` given: the
CLI's ``--cache DIR``); any number of processes share it.

What an entry can and cannot do (the guarantees README lists):

- **Data, never code.** An entry (``<key>.entry``) is a JSON header and raw numeric arrays
  (:func:`encode_entry`): the header holds the structure (numbers, strings, lists, tuples, dicts
  and the few artefact types registered with :func:`storable`, rebuilt from their fields) and
  each array's dtype, shape and offset; the arrays are read with ``np.frombuffer``. Nothing in an
  entry names a function, a module or a class outside that list, so loading one cannot run code.
- **Verified on every read.** The header records the entry's key, the format version and a SHA-256
  over the header and every array's dtype, shape and bytes; a registered type must come back with
  exactly its fields, and the caller's ``fits`` test (the shapes its lattice or robot needs) must
  pass. An entry that fails any of these (truncated, foreign, damaged, wrong-shaped, an old
  format) is set aside in ``<root>/set-aside/`` with one warning line naming it, and rebuilt. A
  hash inside the entry proves integrity, not authorship: a deliberately altered entry can at most
  hold wrong data, which the exact check of every plan refuses.
- **Private.** The directory is created 0700. One that other users can write to (group or other
  write permission, or another owner) is refused (:class:`~pregrasp.errors.PregraspInputError`,
  the CLI's exit 2) unless ``trust=True`` (the CLI's ``--trust-cache``); its entries are then
  still verified.
- **Atomic and built once.** Entries are written to a temporary file and renamed; a builder holds
  an exclusive lock on the key while it builds, so a second process asking for the same key waits
  and reads the first one's result instead of building it again.
"""

from __future__ import annotations

import dataclasses
import fcntl
import hashlib
import json
import math
import os
import stat
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

FORMAT = 2  # 1: pickles (never read again: their files are .pkl); 2: this module's format
SUFFIX = ".entry"
SET_ASIDE = "set-aside"


def remember(memo: dict, key, compute, limit: int):
    """``memo[key]``, from ``compute()`` where it is not there yet; ``memo`` keeps at most ``limit``
    entries, the oldest forgotten first. The in-process memo the modules share (nothing on disk)."""
    if key not in memo:
        if len(memo) >= limit:
            memo.pop(next(iter(memo)))
        memo[key] = compute()
    return memo[key]


def default_root() -> Path:
    env = os.environ.get("PREGRASP_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "pregrasp"


_CODE: list = []


def code_digest() -> str:
    """A digest of the package's source (every module of pregrasp, computed once per process): an
    artefact is keyed by the code that built it, so a change anywhere in the package makes new keys
    (safe: no module that shapes a lattice, a field or a start set can be missed)."""
    if not _CODE:
        h = hashlib.sha256()
        root = Path(__file__).resolve().parent
        for f in sorted(root.rglob("*.py")):
            h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes())
        _CODE.append(h.hexdigest()[:16])
    return _CODE[0]


# -- the data-only format -------------------------------------------------------------------------
_TYPES: dict[str, tuple[type, tuple[str, ...]]] = {}  # stored name -> (class, its stored fields)


def storable(cls=None, *, fields: tuple[str, ...] | None = None):
    """Class decorator: ``cls`` may be stored in a cache entry, as its fields (a dataclass's, or
    ``fields`` for another class: the names its ``__getstate__`` returns, which it must return
    exactly). A stored object is rebuilt by setting those fields on an empty instance: no code of
    the entry's choosing runs."""

    def register(c):
        names = fields if fields is not None else tuple(f.name for f in dataclasses.fields(c))
        _TYPES[c.__qualname__] = (c, tuple(names))
        return c

    return register if cls is None else register(cls)


class EntryError(ValueError):
    """A cache entry that is not what its key says (the reason in the message)."""


def _state(obj) -> dict:
    get = getattr(type(obj), "__getstate__", None)
    st = obj.__getstate__() if get is not None and get is not object.__getstate__ else None
    if not isinstance(st, dict):
        st = dict(vars(obj))
    return st


def _encode(obj, arrays: list) -> object:
    """JSON-able structure of ``obj``; its arrays appended to ``arrays`` (ValueError for anything
    the format does not hold)."""
    if obj is None or isinstance(obj, bool | str):
        return obj
    if isinstance(obj, int | np.integer) and not isinstance(obj, np.bool_):
        return int(obj)
    if isinstance(obj, float | np.floating):
        v = float(obj)
        return v if math.isfinite(v) else {"$float": repr(v)}
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        if obj.dtype.hasobject or obj.dtype.kind not in "biuf":
            raise ValueError(f"an array of dtype {obj.dtype} cannot be stored (numbers and booleans only)")
        arrays.append(np.ascontiguousarray(obj))
        return {"$array": len(arrays) - 1}
    if isinstance(obj, list):
        return [_encode(v, arrays) for v in obj]
    if isinstance(obj, tuple):
        return {"$tuple": [_encode(v, arrays) for v in obj]}
    if isinstance(obj, dict):
        return {"$dict": [[_encode(k, arrays), _encode(v, arrays)] for k, v in obj.items()]}
    name = type(obj).__qualname__
    if _TYPES.get(name, (None,))[0] is type(obj):
        names = _TYPES[name][1]
        st = _state(obj)
        if set(st) != set(names):
            raise ValueError(f"{name}'s state {sorted(st)} is not its stored fields {sorted(names)}")
        return {"$obj": name, "fields": {k: _encode(st[k], arrays) for k in names}}
    raise ValueError(f"a {type(obj).__qualname__} cannot be stored in a cache entry")


def _decode(node, arrays: list):
    if node is None or isinstance(node, bool | int | float | str):
        return node
    if isinstance(node, list):
        return [_decode(v, arrays) for v in node]
    if not isinstance(node, dict) or len(node) not in (1, 2):
        raise EntryError(f"unknown node {str(node)[:60]}")
    if "$array" in node:
        i = node["$array"]
        if not isinstance(i, int) or not 0 <= i < len(arrays):
            raise EntryError(f"array {i!r} is not in the entry")
        return arrays[i]
    if "$float" in node:
        if node["$float"] not in ("inf", "-inf", "nan"):
            raise EntryError(f"float {node['$float']!r}")
        return float(node["$float"])
    if "$tuple" in node:
        return tuple(_decode(v, arrays) for v in _as_list(node["$tuple"]))
    if "$dict" in node:
        out = {}
        for pair in _as_list(node["$dict"]):
            if not isinstance(pair, list) or len(pair) != 2:
                raise EntryError("a dict item is not a (key, value) pair")
            k = _decode(pair[0], arrays)
            try:
                out[k] = _decode(pair[1], arrays)
            except TypeError:
                raise EntryError(f"a dict key of type {type(k).__name__}") from None
        return out
    if "$obj" in node:
        name = node["$obj"]
        if name not in _TYPES:
            raise EntryError(f"type {str(name)[:60]!r} is not one a cache entry may hold")
        cls, names = _TYPES[name]
        fields = node.get("fields")
        if not isinstance(fields, dict) or set(fields) != set(names):
            raise EntryError(f"{name}'s fields are not {list(names)}")
        obj = object.__new__(cls)
        obj.__dict__.update({k: _decode(v, arrays) for k, v in fields.items()})
        return obj
    raise EntryError(f"unknown node {str(node)[:60]}")


def _as_list(v) -> list:
    if not isinstance(v, list):
        raise EntryError(f"expected a list, found {type(v).__name__}")
    return v


MAGIC = b"pregrasp-cache\0"
_HEAD = len(MAGIC) + 8  # the magic, then the header's length (8 bytes, little-endian)
_ALIGN = 64


def _digest(structure, layout, blob) -> str:
    h = hashlib.sha256(json.dumps([structure, layout], sort_keys=True, allow_nan=False).encode())
    h.update(blob)
    return h.hexdigest()


def encode_entry(key: str, obj) -> bytes:
    """The bytes of ``obj``'s entry under ``key`` (ValueError for what the format cannot hold): the
    magic, the JSON header's length and the header, then every array's raw bytes (64-byte aligned).
    The header: format, key, SHA-256, the structure, and each array's (dtype, shape, offset)."""
    arrays: list = []
    structure = _encode(obj, arrays)
    layout, parts, at = [], [], 0
    for a in arrays:
        pad = -at % _ALIGN
        parts += [b"\0" * pad, a.tobytes()]
        at += pad
        layout.append([a.dtype.str, list(a.shape), at])
        at += a.nbytes
    blob = b"".join(parts)
    header = {
        "format": FORMAT,
        "key": key,
        "sha256": _digest(structure, layout, blob),
        "arrays": layout,
        "data": structure,
    }
    text = json.dumps(header, allow_nan=False).encode()
    text += b" " * (-(_HEAD + len(text)) % _ALIGN)
    return MAGIC + len(text).to_bytes(8, "little") + text + blob


def decode_entry(data: bytes | bytearray, key: str):
    """The object of an entry's bytes, verified (EntryError naming what is wrong). Its arrays are
    views of ``data`` (writable where ``data`` is a bytearray)."""
    if data[: len(MAGIC)] != MAGIC or len(data) < _HEAD:
        raise EntryError("not a pregrasp cache entry (no magic)")
    n = int.from_bytes(data[len(MAGIC) : _HEAD], "little")
    if _HEAD + n > len(data):
        raise EntryError("truncated (its header is cut)")
    try:
        header = json.loads(bytes(data[_HEAD : _HEAD + n]).decode())
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise EntryError("its header is not JSON") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise EntryError(f"format {header.get('format') if isinstance(header, dict) else '?'}, not {FORMAT}")
    if header.get("key") != key:
        raise EntryError(f"it holds key {str(header.get('key'))[:60]!r}, not {key!r}")
    blob = memoryview(data)[_HEAD + n :]
    layout = header.get("arrays")
    if header.get("sha256") != _digest(header.get("data"), layout, blob):
        raise EntryError("truncated or damaged (its content does not match its SHA-256)")
    try:
        arrays = []
        for dtype, shape, offset in layout:
            dt = np.dtype(dtype)
            if dt.hasobject or dt.kind not in "biuf":
                raise EntryError(f"an array of dtype {dt}")
            count = int(np.prod(shape, dtype=np.int64))
            if offset < 0 or offset + count * dt.itemsize > len(blob):
                raise EntryError("an array lies outside the entry")
            arrays.append(np.frombuffer(blob, dt, count, offset).reshape(shape))
        return _decode(header["data"], arrays)
    except EntryError:
        raise
    except (TypeError, ValueError, KeyError, AttributeError, RecursionError) as e:
        raise EntryError(f"malformed structure ({type(e).__name__}: {e})") from None


# -- the directory ----------------------------------------------------------------------------------
def check_private(root: Path, trust: bool = False, option: str = "--cache") -> None:
    """Refuse a cache directory that other users can write to (PregraspInputError: the CLI exits
    2), unless ``trust``. A directory not yet there is fine: it is created 0700."""
    from .errors import PregraspInputError

    try:
        st = root.stat()
    except FileNotFoundError:
        return
    except OSError as e:
        raise PregraspInputError(root, option, f"cannot be used ({e.strerror})", "a directory") from None
    if not stat.S_ISDIR(st.st_mode):
        raise PregraspInputError(root, option, "is not a directory", "a directory for the cache")
    mode = stat.S_IMODE(st.st_mode)
    others = []
    if st.st_uid != os.geteuid():
        others.append(f"it belongs to user {st.st_uid}")
    if mode & (stat.S_IWGRP | stat.S_IWOTH):
        others.append(f"its mode {mode:04o} lets other users write")
    if others and not trust:
        raise PregraspInputError(
            root,
            option,
            "is writable by others (" + ", ".join(others) + "): whoever writes there chooses what this "
            "run reads",
            "a private directory (chmod 700), or --trust-cache to use it all the same (entries are "
            "still verified)",
        )


def warn(message: str) -> None:
    print(f"pregrasp: warning: {message}", file=sys.stderr, flush=True)


class ArtifactCache:
    """Artefacts by key in one directory (module docstring). ``events`` counts, per kind, the
    ``hit``s (read from disk), ``build``s (built here, then stored) and ``bad`` entries (set aside,
    then rebuilt). ``trust``: use a directory that others can write to (:func:`check_private`)."""

    def __init__(self, root: str | Path | None = None, trust: bool = False):
        self.root = Path(root) if root is not None else default_root()
        self.trust = trust
        self.events: Counter = Counter()
        check_private(self.root, trust)

    @staticmethod
    def key(kind: str, *parts) -> str:
        h = hashlib.sha256(kind.encode())
        for p in parts:
            h.update(b"\0" + repr(p).encode())
        return f"{kind}-{h.hexdigest()[:32]}"

    def path(self, key: str) -> Path:
        return self.root / f"{key}{SUFFIX}"

    def _mkdir(self) -> None:
        if not self.root.is_dir():
            self.root.mkdir(mode=0o700, parents=True, exist_ok=True)

    def load(self, key: str, fits=None):
        """The stored artefact, or None: absent, or not what its key says (then set aside, with a
        warning, to be rebuilt). ``fits(obj)``: the caller's test of what it needs (types, shapes)."""
        path = self.path(key)
        try:
            with open(path, "rb") as f:
                data = bytearray(os.fstat(f.fileno()).st_size)
                f.readinto(data)
        except FileNotFoundError:
            return None
        except OSError as e:
            self._set_aside(path, f"cannot be read ({e.strerror})")
            return None
        try:
            obj = decode_entry(data, key)
            if fits is not None and not fits(obj):
                raise EntryError("it does not hold what this run needs (type or shape)")
        except EntryError as e:
            self._set_aside(path, str(e))
            return None
        return obj

    def _set_aside(self, path: Path, why: str) -> None:
        kind = path.name.split("-", 1)[0]
        self.events[f"{kind}_bad"] += 1
        dest = self.root / SET_ASIDE / f"{path.name}.{time.strftime('%Y%m%dT%H%M%S')}.{os.getpid()}"
        try:
            dest.parent.mkdir(mode=0o700, exist_ok=True)
            os.replace(path, dest)
            where = f"set aside as {dest}"
        except FileNotFoundError:  # another process set it aside first
            where = "set aside by another process"
        except OSError as e:
            where = f"could not be set aside ({e.strerror})"
        warn(f"cache entry {path}: {why}; {where}, rebuilding it")

    def store(self, key: str, obj) -> None:
        self.install(self.path(key).name, encode_entry(key, obj))

    def install(self, name: str, data: bytes) -> None:
        """An entry's file ``name`` written atomically (a stored artefact, or one shipped from
        another machine's cache: verified when read, like any other); one already there is left
        as it is."""
        if "/" in name or name.startswith(".") or not name.endswith(SUFFIX):
            raise ValueError(f"{name!r} is not a cache entry's file name")
        path = self.root / name
        if path.exists():
            return
        self._mkdir()
        fd, tmp = tempfile.mkstemp(dir=self.root, prefix=f".{name}.", suffix=".part")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def get_or_build(self, kind: str, key: str, build, fits=None):
        """The artefact of ``key``: read if stored (and verified, ``fits`` included: :meth:`load`),
        else built by ``build()`` (under the key's lock, so that concurrent processes build it
        once) and stored."""
        obj = self.load(key, fits)
        if obj is not None:
            self.events[f"{kind}_hit"] += 1
            return obj
        self._mkdir()
        with open(self.root / f".{key}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                obj = self.load(key, fits)  # built by another process while this one waited
                if obj is not None:
                    self.events[f"{kind}_hit"] += 1
                    return obj
                obj = build()
                self.store(key, obj)
                self.events[f"{kind}_build"] += 1
                return obj
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
