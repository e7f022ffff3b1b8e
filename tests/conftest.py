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
# does; the workers then load them from the cache.
WARM_UP = (
    "from pregrasp import plan; plan('book_01', 'reconfiguration', seed=0)",
    "from pregrasp import plan; plan('drill_01', 'reconfiguration', seed=0)",
)
# the modules whose kernels the warm-up compiles: it is skipped when each has a cache index
# written since the module last changed
WARMED = (
    "broad_phase.py",
    "chomp/constraints.py",
    "chomp/costs.py",
    "chomp/optimizer.py",
    "drill/torque.py",
    "planners/sphere_check.py",
    "push/field.py",
    "push/lattice.py",
    "robot/held.py",
    "robot/kinematics.py",
    "scene/collision.py",
)


def _kernels_cached() -> bool:
    src = ROOT / "src" / "pregrasp"
    for rel in WARMED:
        py = src / rel
        index = (py.parent / "__pycache__").glob(f"{py.stem}.*.nbi")
        if not any(i.stat().st_mtime >= py.stat().st_mtime for i in index):
            return False
    return True


def pytest_configure(config):
    """In the xdist controller of a parallel run: compile the kernels once (see WARM_UP)."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    if _kernels_cached():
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
    sys.stderr.write(
        f"numba kernels compiled once before the workers start: {time.perf_counter() - t0:.0f} s\n"
    )


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
