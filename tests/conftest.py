import hashlib
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))  # tools/replay_check.py

# numba compiles a kernel the first time it runs and caches it beside its source (cache=True). In
# a fresh clone every xdist worker would compile the same kernels at the same time (about 30 s of
# one core each for a plan's). Before the workers start, two processes compile them once, in
# parallel: a book plan and a drill plan, which between them run nearly every kernel the suite
# does; the workers then load them from the cache. Skipped when the kernels' sources are those the
# last warm-up compiled (STAMP).
WARM_UP = (
    "from pregrasp import plan; plan('book_01', 'reconfiguration', seed=0)",
    "from pregrasp import plan; plan('drill_01', 'reconfiguration', seed=0)",
)
# the warm-up's stamp: the digest of the kernels' sources it compiled (numba's cache sits beside
# them, so the stamp does too, in the package's own __pycache__, never committed)
STAMP = ROOT / "src" / "pregrasp" / "__pycache__" / "kernel-warm-up.sha256"


def _kernel_sources_digest() -> str:
    """SHA-256 over the source of every module with a numba kernel (what numba's cache is keyed by)."""
    h = hashlib.sha256()
    for py in sorted((ROOT / "src" / "pregrasp").rglob("*.py")):
        text = py.read_bytes()
        if b"@njit" in text:
            h.update(py.name.encode() + text)
    return h.hexdigest()


def pytest_configure(config):
    """In the xdist controller of a parallel run: compile the kernels once (see WARM_UP)."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    digest = _kernel_sources_digest()
    if STAMP.is_file() and STAMP.read_text() == digest:  # compiled since the kernels last changed
        return
    t0 = time.perf_counter()
    procs = [
        subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        for code in WARM_UP
    ]
    for code, p in zip(WARM_UP, procs, strict=True):
        _, err = p.communicate()
        if p.returncode:  # the tests will say what is wrong; the warm-up only says that it failed
            last = err.decode(errors="replace").strip().splitlines()[-1:] or ["(no output)"]
            sys.stderr.write(f"kernel warm-up `{code}` failed: {last[0]}\n")
    if all(p.returncode == 0 for p in procs):
        STAMP.parent.mkdir(exist_ok=True)
        STAMP.write_text(digest)
    sys.stderr.write(
        f"numba kernels compiled once before the workers start: {time.perf_counter() - t0:.0f} s\n"
    )


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
