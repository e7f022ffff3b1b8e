"""Work done once: content-addressed artefacts on disk (a scene's push lattice, its cost field from
the object's start, a book task's start set).

An artefact's key is a SHA-256 of what shapes it: its kind, the scene's content
(:meth:`Scene.fingerprint`, the robot included), the options it was built with, and the package's
source (:func:`code_digest`: a change to the code makes new keys, so no stale artefact is ever
read). Entries are pickles written atomically (a temporary file renamed), so any
number of processes of one machine share one directory; a builder holds an exclusive lock on the
key while it builds, so a second process asking for the same key waits and reads the first one's
result instead of building it again. The directory is ``~/.cache/pregrasp`` (or $PREGRASP_CACHE,
or the ``root`` given: the CLI's ``--cache DIR``).
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import pickle
import tempfile
from collections import Counter
from pathlib import Path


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


class ArtifactCache:
    """Pickled artefacts by key in one directory (module docstring). ``events`` counts, per kind,
    the ``hit``s (read from disk) and ``build``s (built here, then stored)."""

    def __init__(self, root: str | Path | None = None):
        self.root = Path(root) if root is not None else default_root()
        self.events: Counter = Counter()

    @staticmethod
    def key(kind: str, *parts) -> str:
        h = hashlib.sha256(kind.encode())
        for p in parts:
            h.update(b"\0" + repr(p).encode())
        return f"{kind}-{h.hexdigest()[:32]}"

    def path(self, key: str) -> Path:
        return self.root / f"{key}.pkl"

    def load(self, key: str):
        """The stored artefact, or None (absent, or unreadable: then rebuilt)."""
        try:
            with open(self.path(key), "rb") as f:
                return pickle.load(f)
        except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError):
            return None

    def store(self, key: str, obj) -> None:
        self.install(self.path(key).name, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))

    def install(self, name: str, data: bytes) -> None:
        """An entry's file ``name`` written atomically (a stored artefact, or one shipped from
        another machine's cache); one already there is left as it is."""
        path = self.root / name
        if path.exists():
            return
        self.root.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=self.root, prefix=f".{name}.", suffix=".part")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def get_or_build(self, kind: str, key: str, build):
        """The artefact of ``key``: read if stored, else built by ``build()`` (under the key's lock,
        so that concurrent processes build it once) and stored."""
        obj = self.load(key)
        if obj is not None:
            self.events[f"{kind}_hit"] += 1
            return obj
        self.root.mkdir(parents=True, exist_ok=True)
        with open(self.root / f".{key}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                obj = self.load(key)  # built by another process while this one waited
                if obj is not None:
                    self.events[f"{kind}_hit"] += 1
                    return obj
                obj = build()
                self.store(key, obj)
                self.events[f"{kind}_build"] += 1
                return obj
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
