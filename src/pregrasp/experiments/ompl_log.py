"""Benchmark results in OMPL's benchmark log format, which OMPL's ``ompl_benchmark_statistics``
turns into its SQLite database and Planner Arena (plannerarena.org) plots.

One log per scene (an OMPL *experiment*); in it one *planner* block per algorithm and alpha (the
algorithm's name, alpha as its one common property, so each alpha is its own planner
configuration); one *run* per case: an H1 case (a seed: the start sampled on the constraint
surface) at the benchmark's alpha, and an H2 case at each alpha of the sweep. A run's properties
are the ones OMPL's tools expect -- ``time`` (s: the case's planning time under the equal budget),
``solved``, ``solution length`` (the transport's length in joint space, rad) -- and ours: the total
cost and its terms, the restarts, the single-run time, the stage a failure stopped at.

Format (as ``ompl_benchmark_statistics`` parses it): a header (library and version, experiment
name, experiment properties, host, date, setup, random seed, limits, run count, total time),
then ``<n> planners``, and per planner its name, ``<n> common properties`` and those lines,
``<n> properties`` with ``<name> <TYPE>`` lines, ``<n> runs`` with one line of ``value; `` per
run, and a ``.``.
"""

from __future__ import annotations

import platform
import time
from collections import defaultdict
from pathlib import Path

from ..algorithms import PAPER
from ..io import write_text_atomic
from .book_bench import read_done

# (log property, its SQL type, the row's key in an algorithm's summary or a function of it)
PROPERTIES = (
    ("time", "REAL", lambda a: a.get("equal_time_s", a.get("time_s"))),
    ("solved", "BOOLEAN", lambda a: int(bool(a.get("success")))),
    ("solution length", "REAL", lambda a: a.get("transport_length_rad")),
    ("total cost", "REAL", lambda a: a.get("total")),
    ("transport cost", "REAL", lambda a: a.get("transport")),
    ("reconfiguration m", "REAL", lambda a: a.get("reconfiguration_m")),
    ("single run time", "REAL", lambda a: a.get("single_run_s", a.get("time_s"))),
    ("restarts", "INTEGER", lambda a: max(0, int(a.get("runs", 1)) - 1)),
    ("stage", "VARCHAR(64)", lambda a: a.get("stage") or ""),
)


def _value(v) -> str:
    if v is None:
        return ""  # read back as NULL
    if isinstance(v, float):
        return repr(v) if v == v and abs(v) != float("inf") else ""
    return str(v).replace(";", ",")


def ompl_log_text(scene: str, rows: list[dict], total_s: float | None = None) -> str:
    """The log of one scene's rows (module docstring)."""
    from .. import __version__

    runs = defaultdict(list)  # (algorithm, alpha) -> [algorithm summary]
    for r in sorted(rows, key=lambda r: (r["kind"], r.get("seed", 0), r.get("alpha", 0.0))):
        for alg in PAPER:
            if alg in r["algorithms"]:
                runs[(alg, float(r.get("alpha", 1.0)))].append(r["algorithms"][alg])
    n_h1 = sum(r["kind"] == "h1" for r in rows)
    spent = (
        total_s
        if total_s is not None
        else sum(
            sum((a.get("equal_time_s") or a.get("time_s") or 0.0) for a in r["algorithms"].values())
            for r in rows
        )
    )
    out = [
        f"pregrasp version {__version__}",
        f"Experiment {scene.replace(' ', '_')}",
        "2 experiment properties",
        f"h1 cases INTEGER = {n_h1}",
        f"h2 cases INTEGER = {len(rows) - n_h1}",
        f"Running on {platform.node() or 'localhost'}",
        f"Starting at {time.strftime('%Y-%m-%d %H:%M:%S')}",
        "<<<|",
        f"pregrasp book-to-shelf benchmark (H1 seeds, H2 alpha sweep) on scene {scene}",
        "|>>>",
        "<<<|",
        platform.processor() or platform.machine(),
        "|>>>",
        "0 is the random seed",
        "0 seconds per run",
        "0 MB per run",
        f"{max((len(v) for v in runs.values()), default=0)} runs per planner",
        f"{spent:.6g} seconds spent to collect the data",
        "0 enum types",
        f"{len(runs)} planners",
    ]
    for (alg, alpha), summaries in sorted(runs.items()):
        out += [alg, "1 common properties", f"alpha = {alpha:g}", f"{len(PROPERTIES)} properties"]
        out += [f"{name} {typ}" for name, typ, _ in PROPERTIES]
        out.append(f"{len(summaries)} runs")
        for a in summaries:
            out.append("".join(f"{_value(get(a))}; " for _, _, get in PROPERTIES))
        out.append(".")
    return "\n".join(out) + "\n"


def write_ompl_logs(rows: list[dict], directory: str | Path) -> list[Path]:
    """One log per scene of ``rows`` into ``directory`` (``<scene>.log``, written atomically)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    by_scene = defaultdict(list)
    for r in rows:
        by_scene[r["scene"]].append(r)
    paths = []
    for scene, rs in sorted(by_scene.items()):
        p = directory / f"{scene}.log"
        write_text_atomic(p, ompl_log_text(scene, rs))
        paths.append(p)
    return paths


def convert_jsonl(results: str | Path, directory: str | Path) -> list[Path]:
    """The converter: an existing results.jsonl (``pregrasp bench book``'s) to OMPL logs."""
    return write_ompl_logs(read_done(Path(results), repair=False), directory)
